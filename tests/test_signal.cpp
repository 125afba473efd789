// Signals (SPEC §4): value and exact derivatives against closed forms and
// against central finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "quadsim/core/exogenous.hpp"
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

TEST(ExogenousSource, PhasorsMatchDirectEvaluationOverALongRun) {
  // The phasor rotation (exogenous.hpp) must agree with Signal::evaluate at every
  // stage time of 10^6 steps, including across resynchronisations.
  constexpr double kDt = 1e-4;
  std::array<Signal, kChannels> references, disturbances;
  references[0] = rich_signal();
  references[5].slope = 0.5;
  references[3].sines = {{1.0, 1.0, 0.0}};
  disturbances[2].sines = {{1.3, 0.8, 0.1}, {0.2, 7.0, 0.0}};
  disturbances[4].offset = 0.7;
  ExogenousSource source(references, disturbances, kDt);
  Exogenous at_step, at_mid;
  double worst = 0.0;
  const auto compare = [&](const Exogenous& exo, double t) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      const SignalValue r = references[i].evaluate(t);
      worst = std::max({worst, std::abs(exo.reference[i] - r.value),
                        std::abs(exo.reference_rate[i] - r.rate),
                        std::abs(exo.reference_acceleration[i] - r.acceleration),
                        std::abs(exo.disturbance[i] - disturbances[i].value(t))});
    }
  };
  for (long long k = 0; k < 1'000'000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    source.at_step(at_step);
    source.at_midpoint(at_mid);
    if (k % 97 == 0 || k % ExogenousSource::kResyncSteps == ExogenousSource::kResyncSteps - 1) {
      compare(at_step, t);
      compare(at_mid, t + 0.5 * kDt);
    }
    source.advance();
  }
  // The ramp reaches 50 at t = 100 s, so values are O(10): 1e-12 is ~100 ulp.
  EXPECT_LT(worst, 1e-12);
  EXPECT_DOUBLE_EQ(source.time(), 100.0);
}

TEST(ExogenousSource, SeekEvaluatesDirectly) {
  std::array<Signal, kChannels> references, disturbances;
  references[1] = rich_signal();
  ExogenousSource source(references, disturbances, 1e-3);
  source.seek(12345);
  Exogenous exo;
  source.at_step(exo);
  const SignalValue expected = references[1].evaluate(12.345);
  EXPECT_NEAR(exo.reference[1], expected.value, 1e-15);
  EXPECT_NEAR(exo.reference_acceleration[1], expected.acceleration, 1e-15);
}

}  // namespace
}  // namespace quadsim
