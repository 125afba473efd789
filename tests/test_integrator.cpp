// Integrators (SPEC §6): order of accuracy by halving dt, and RK4 exactness on
// polynomials of degree <= 4 in t.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>

#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/integrator.hpp"

namespace quadsim {
namespace {

using State1 = Eigen::Matrix<double, 1, 1>;
using State2 = Eigen::Matrix<double, 2, 1>;

/// Integrates dx/dt = f(t, x) from 0 to t_end with n steps, t_k = k dt.
template <class State, class F>
State integrate(F f, State x, double t_end, long long n, bool rk4) {
  const double dt = t_end / static_cast<double>(n);
  Rk4Workspace<State> workspace;
  for (long long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto rhs = [&](StagePoint point, const State& state, State& dx) {
      dx = f(stage_time(t, dt, point), state);
      return true;
    };
    State k1;
    rhs(StagePoint::start, x, k1);
    if (rk4) {
      rk4_step(rhs, x, k1, dt, workspace);
    } else {
      euler_step(x, k1, dt);
    }
  }
  return x;
}

// Harmonic oscillator x'' = -x: x = cos t, v = -sin t.
State2 oscillator(double, const State2& x) { return State2(x[1], -x[0]); }

double oscillator_error(long long n, bool rk4) {
  const State2 x = integrate<State2>(oscillator, State2(1.0, 0.0), 2.0, n, rk4);
  return std::hypot(x[0] - std::cos(2.0), x[1] + std::sin(2.0));
}

TEST(Integrator, EulerIsFirstOrder) {
  // GIVEN the error at n and 2n steps WHEN halving dt THEN it halves (ratio 2).
  const double ratio = oscillator_error(2000, false) / oscillator_error(4000, false);
  EXPECT_NEAR(ratio, 2.0, 0.02);
}

TEST(Integrator, Rk4IsFourthOrder) {
  // Halving dt divides the error by 2^4 = 16.
  const double ratio = oscillator_error(50, true) / oscillator_error(100, true);
  EXPECT_NEAR(ratio, 16.0, 0.3);
}

TEST(Integrator, Rk4IsExactForQuarticSolution) {
  // For a right-hand side in t only, RK4 is Simpson's rule, exact for integrands
  // up to degree 3: x' = 4t^3 - 3t^2 + 2t + 1 gives x = x0 + t^4 - t^3 + t^2 + t.
  const auto cubic = [](double t, const State1&) {
    return State1(4 * t * t * t - 3 * t * t + 2 * t + 1);
  };
  const State1 x = integrate<State1>(cubic, State1(0.5), 1.7, 7, true);
  const double t = 1.7;
  EXPECT_NEAR(x[0], 0.5 + std::pow(t, 4) - std::pow(t, 3) + t * t + t, 1e-13);
}

TEST(Integrator, EulerIsExactForConstantRate) {
  const auto f = [](double, const State1&) { return State1(3.0); };
  const State1 x = integrate<State1>(f, State1(1.0), 2.0, 8, false);
  EXPECT_NEAR(x[0], 7.0, 1e-14);
}

TEST(Integrator, Rk4StopsAndLeavesStateWhenRhsFails) {
  State1 x(1.0);
  const State1 k1(1.0);
  Rk4Workspace<State1> workspace;
  const auto failing = [](StagePoint point, const State1&, State1& dx) {
    dx = State1(1.0);
    return point != StagePoint::end;
  };
  EXPECT_FALSE(rk4_step(failing, x, k1, 0.1, workspace));
  EXPECT_EQ(x[0], 1.0);
}

// The final combination is the caller's when given (a batch's, which also sums
// |x_{k+1}|): called once with dt / 6 and the four stages, not after a failure.
TEST(Integrator, Rk4HandsItsStagesToTheGivenCombination) {
  const auto rhs = [](StagePoint, const State2& state, State2& dx) {
    dx = oscillator(0.0, state);
    return true;
  };
  const State2 x(1.0, 0.5);
  const State2 k1 = oscillator(0.0, x);
  Rk4Workspace<State2> workspace;
  State2 plain, given;
  ASSERT_TRUE(rk4_step(rhs, x, k1, 0.1, workspace, plain));
  int calls = 0;
  double h6 = 0.0;
  const auto combine = [&](State2& out, const State2& from, double h, const State2& d1,
                           const State2& d2, const State2& d3, const State2& d4) {
    ++calls;
    h6 = h;
    EXPECT_EQ(&from, &x);
    EXPECT_EQ(&d1, &k1);
    add_rk4_increment(out, from, h, d1, d2, d3, d4);
  };
  ASSERT_TRUE(rk4_step(rhs, x, k1, 0.1, workspace, given, combine));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(h6, 0.1 / 6.0);
  EXPECT_EQ(std::memcmp(plain.data(), given.data(), sizeof plain), 0);
  EXPECT_NE(given[0], x[0]);

  const auto failing = [](StagePoint point, const State2&, State2& dx) {
    dx = State2(1.0, 1.0);
    return point != StagePoint::end;
  };
  EXPECT_FALSE(rk4_step(failing, x, k1, 0.1, workspace, given, combine));
  EXPECT_EQ(calls, 1);
}

// A right-hand side that takes the stage's state unevaluated (a batch's paper
// loop) gets the bits of one that takes it stored: the same x + h k per component.
TEST(Integrator, Rk4StageStateUnevaluatedGivesTheStoredStagesBits) {
  using Lane = simd::Lanes<2>;
  using State = LaneState<Lane, 2>;
  const auto f = [](const auto& state, State& dx) {
    dx[0] = state[1];
    dx[1] = -state[0] * state[0] * state[0] - 0.3 * state[1];  // Duffing, damped
  };
  const auto stored = [&](StagePoint, const State& state, State& dx) {
    f(state, dx);
    return true;
  };
  const auto unevaluated = [&](StagePoint, const StageStateOf<State>& state, State& dx) {
    f(state, dx);
    return true;
  };
  State a, b;
  a[0] = Lane{1.0, -0.7};
  a[1] = Lane{0.1, 2.3};
  b = a;
  Rk4Workspace<State> workspace;
  for (int k = 0; k < 1000; ++k) {
    State k1;
    f(a, k1);
    ASSERT_TRUE(rk4_step(stored, a, k1, 1e-2, workspace));
    f(b, k1);
    ASSERT_TRUE(rk4_step(unevaluated, b, k1, 1e-2, workspace));
  }
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof a), 0);
  EXPECT_NE(a[0][0], 1.0);  // the state moved
}

}  // namespace
}  // namespace quadsim
