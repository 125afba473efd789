// Signals (SPEC §4): value and exact derivatives against closed forms and
// against central finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "quadsim/core/signal.hpp"

namespace quadsim {
namespace {

Signal rich_signal() {
  Signal s;
  s.offset = 0.3;
  s.slope = -0.2;
  s.sines = {{1.3, 0.5, 0.25}, {0.4, 2.0, -1.0}};
  return s;
}

TEST(Signal, ZeroSignalIsZeroEverywhere) {
  const Signal zero;
  EXPECT_TRUE(zero.is_zero());
  for (double t : {0.0, 1.0, 12.5}) {
    const SignalValue v = zero.evaluate(t);
    EXPECT_EQ(v.value, 0.0);
    EXPECT_EQ(v.rate, 0.0);
    EXPECT_EQ(v.acceleration, 0.0);
  }
}

TEST(Signal, MatchesClosedForm) {
  const Signal s = rich_signal();
  EXPECT_FALSE(s.is_zero());
  for (double t : {0.0, 0.7, 3.0, 14.9}) {
    const double a1 = 0.5 * t + 0.25, a2 = 2.0 * t - 1.0;
    const SignalValue v = s.evaluate(t);
    EXPECT_NEAR(v.value, 0.3 - 0.2 * t + 1.3 * std::sin(a1) + 0.4 * std::sin(a2), 1e-15);
    EXPECT_NEAR(v.rate, -0.2 + 1.3 * 0.5 * std::cos(a1) + 0.4 * 2.0 * std::cos(a2), 1e-15);
    EXPECT_NEAR(v.acceleration, -1.3 * 0.25 * std::sin(a1) - 0.4 * 4.0 * std::sin(a2), 1e-15);
  }
}

TEST(Signal, DerivativesMatchCentralDifferences) {
  // Central differences have O(h^2) error; with h = 1e-4 and unit-scale
  // derivatives the error is ~1e-8, far below any formula mistake (O(1)).
  const Signal s = rich_signal();
  constexpr double kH = 1e-4;
  for (double t : {0.1, 2.0, 7.3}) {
    const SignalValue v = s.evaluate(t);
    const double rate_fd = (s.value(t + kH) - s.value(t - kH)) / (2 * kH);
    const double accel_fd = (s.evaluate(t + kH).rate - s.evaluate(t - kH).rate) / (2 * kH);
    EXPECT_NEAR(v.rate, rate_fd, 1e-7);
    EXPECT_NEAR(v.acceleration, accel_fd, 1e-7);
  }
}

TEST(Signal, RampHasConstantRateAndNoAcceleration) {
  Signal ramp;
  ramp.slope = 0.5;  // the paper's z reference, 0.5 t
  const SignalValue v = ramp.evaluate(4.0);
  EXPECT_DOUBLE_EQ(v.value, 2.0);
  EXPECT_DOUBLE_EQ(v.rate, 0.5);
  EXPECT_DOUBLE_EQ(v.acceleration, 0.0);
}

}  // namespace
}  // namespace quadsim
