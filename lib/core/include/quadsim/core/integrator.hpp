// Fixed-step explicit integrators (SPEC §6). The right-hand side is called with
// the stage point rather than a time, so that the caller can evaluate the
// time-dependent signals once per distinct stage time (t, t + dt/2, t + dt).
//
// Classical RK4 (Butcher tableau):
//    0  |
//   1/2 | 1/2
//   1/2 | 0    1/2
//    1  | 0    0    1
//   ----+-------------------
//       | 1/6  1/3  1/3  1/6
#pragma once

#include <cstddef>
#include <type_traits>

namespace quadsim {

enum class StagePoint { start, mid, end };  // t, t + dt/2, t + dt

constexpr double stage_time(double t, double dt, StagePoint point) {
  switch (point) {
    case StagePoint::start:
      return t;
    case StagePoint::mid:
      return t + 0.5 * dt;
    case StagePoint::end:
      return t + dt;
  }
  return t;
}

/// Workspace for rk4_step, so that a step allocates nothing.
template <class State>
struct Rk4Workspace {
  State k2, k3, k4, stage;
};

/// out = x + h k, and x += h6 (k1 + 2 k2 + 2 k3 + k4): for a State with
/// element-wise arithmetic (an Eigen vector). A batch's state overloads both
/// with the same operations in one pass (closed_loop.hpp). Forced inline and
/// flattened: Eigen's assignment loop, left out of line once several loops of one
/// file use it, cost case 3 1.2 M more instructions (callgrind).
template <class State>
[[gnu::always_inline, gnu::flatten]] inline void add_scaled(State& out, const State& x, double h,
                                                            const State& k) {
  out = x + h * k;
}
/// out = x + h6 (k1 + 2 k2 + 2 k3 + k4); out may be x.
template <class State>
[[gnu::always_inline, gnu::flatten]] inline void add_rk4_increment(State& out, const State& x,
                                                                   double h6, const State& k1,
                                                                   const State& k2,
                                                                   const State& k3,
                                                                   const State& k4) {
  out = x + h6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// Component i of x + h6 (k1 + 2 k2 + 2 k3 + k4), in the order Eigen evaluates
/// add_rk4_increment's expression: a batch's combinations compute each
/// component so (closed_loop.hpp, lockstep.hpp).
template <class State>
[[gnu::always_inline]] inline auto rk4_component(const State& x, double h6, const State& k1,
                                                 const State& k2, const State& k3,
                                                 const State& k4, std::size_t i) {
  return x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/// A stage's state x + h k, unevaluated: component i is add_scaled's, computed
/// where the right-hand side reads it, so that the stage state is not stored and
/// read back (a batch's, docs/performance.md).
template <class State>
struct StageStateOf {
  const State& x;
  double h;
  const State& k;
  [[gnu::always_inline]] auto operator[](std::size_t i) const { return x[i] + h * k[i]; }
};

/// The final combination rk4_step does unless it is given another (one that
/// also reads the new state while it is in registers).
struct Rk4Increment {
  template <class State>
  [[gnu::always_inline]] void operator()(State& out, const State& x, double h6, const State& k1,
                                         const State& k2, const State& k3,
                                         const State& k4) const {
    add_rk4_increment(out, x, h6, k1, k2, k3, k4);
  }
};

/// out = x + dt/6 (k1 + 2 k2 + 2 k3 + k4); out may be x. `k1` = f(start, x) is
/// passed in because the simulation loop evaluates it anyway to record the sample
/// at t_k. `f(StagePoint, const State&, State&)` returns false on failure, which
/// stops the step (out unwritten) and is returned; an f that takes a
/// `const StageStateOf<State>&` instead gets each stage's state unevaluated. With
/// out apart from x, the loop keeps x_k without copying it (the state of the
/// last good sample on divergence). combine(out, x, dt/6, k1, k2, k3, k4) sets
/// out, as add_rk4_increment does (Rk4Increment, unless given another). Out of
/// line: inlined into the single run's loop, case 3 took 5.7 M more
/// instructions (callgrind).
template <class State, class Rhs, class Combine = Rk4Increment>
[[gnu::noinline]] bool rk4_step(Rhs&& f, const State& x, const State& k1, double dt,
                                Rk4Workspace<State>& w, State& out, Combine&& combine = {}) {
  const auto stage = [&](double h, const State& k) -> decltype(auto) {
    if constexpr (std::is_invocable_v<Rhs, StagePoint, const StageStateOf<State>&, State&>) {
      return StageStateOf<State>{x, h, k};
    } else {
      add_scaled(w.stage, x, h, k);
      return static_cast<const State&>(w.stage);
    }
  };
  const double half_dt = 0.5 * dt;
  if (!f(StagePoint::mid, stage(half_dt, k1), w.k2)) return false;
  if (!f(StagePoint::mid, stage(half_dt, w.k2), w.k3)) return false;
  if (!f(StagePoint::end, stage(dt, w.k3), w.k4)) return false;
  combine(out, x, dt / 6.0, k1, w.k2, w.k3, w.k4);
  return true;
}
/// x <- x + dt/6 (k1 + 2 k2 + 2 k3 + k4), x unchanged on failure.
template <class State, class Rhs>
bool rk4_step(Rhs&& f, State& x, const State& k1, double dt, Rk4Workspace<State>& w) {
  return rk4_step(f, x, k1, dt, w, x);
}

/// out = x + dt k1, with k1 = f(start, x); out may be x.
template <class State>
void euler_step(const State& x, const State& k1, double dt, State& out) {
  add_scaled(out, x, dt, k1);
}
template <class State>
void euler_step(State& x, const State& k1, double dt) {
  euler_step(x, k1, dt, x);
}

}  // namespace quadsim
