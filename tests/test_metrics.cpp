// Metrics (SPEC §7) on signals whose integrals are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "quadsim/core/metrics.hpp"

namespace quadsim {
namespace {

constexpr double kPi = std::numbers::pi;

/// Feeds e_i(t) = error(t) on every channel, d = disturbance(t),
/// d_hat = estimate(t), u_j = control(k), for k = 0..n at t = k dt.
template <class E, class D, class Dh, class U>
MetricTables run(double dt, long long n, E error, D disturbance, Dh estimate, U control) {
  MetricsAccumulator acc(dt);
  for (long long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    acc.add(t, filled(error(t)), filled(disturbance(t)), filled(estimate(t)),
            filled(control(k)));
  }
  return acc.finish();
}

const auto zero = [](auto) { return 0.0; };

TEST(Metrics, TrapezoidOfLinearErrorIsExact) {
  // e(t) = 1 - 2t on [0, 1]: IAE = 1/2 exactly (|e| is piecewise linear with its
  // kink at a sample); ISE = 1/3 + h^2/3 (trapezoid error (b-a) h^2 f''/12, f''=8).
  constexpr double kDt = 1e-3;
  const auto e = [](double t) { return 1.0 - 2.0 * t; };
  const MetricTables m = run(kDt, 1000, e, zero, zero, zero);
  for (const TrackingMetrics& tr : m.tracking) {
    EXPECT_NEAR(tr.IAE, 0.5, 1e-14);
    EXPECT_NEAR(tr.ISE, 1.0 / 3.0 + kDt * kDt * 8.0 / 12.0, 1e-14);
    EXPECT_NEAR(tr.RMSE, std::sqrt(tr.ISE / 1.0), 1e-15);
    EXPECT_DOUBLE_EQ(tr.max_abs, 1.0);
    EXPECT_NEAR(tr.final_abs, 1.0, 1e-15);
  }
}

TEST(Metrics, IntegralsOfSineMatchClosedFormsToSecondOrder) {
  // e = sin t on [0, pi]: ISE = pi/2, IAE = 2, ITAE = int t sin t = pi.
  // The trapezoid rule errs by O(h^2) ~ 1e-7 here.
  constexpr long long kN = 10000;
  const double dt = kPi / kN;
  const auto e = [](double t) { return std::sin(t); };
  const MetricTables m = run(dt, kN, e, zero, zero, zero);
  EXPECT_NEAR(m.tracking[0].ISE, kPi / 2.0, 1e-7);
  EXPECT_NEAR(m.tracking[0].IAE, 2.0, 1e-7);
  EXPECT_NEAR(m.tracking[0].ITAE, kPi, 1e-7);
  EXPECT_NEAR(m.tracking[0].max_abs, 1.0, 1e-7);
  EXPECT_NEAR(m.tracking[0].final_abs, 0.0, 1e-12);
}

TEST(Metrics, FitOfLaggedSineIsOneMinusChordLength) {
  // d = sin t, d_hat = sin(t - delta) over 10 full periods: ||d - d_hat|| /
  // ||d - mean d|| = |1 - exp(-i delta)| = 2 sin(delta/2).
  constexpr long long kN = 200000;
  const double dt = 20.0 * kPi / kN;
  const double delta = 0.05;
  const auto d = [](double t) { return std::sin(t); };
  const auto d_hat = [&](double t) { return std::sin(t - delta); };
  const MetricTables m = run(dt, kN, zero, d, d_hat, zero);
  const double expected = 100.0 * (1.0 - 2.0 * std::sin(delta / 2.0));
  EXPECT_NEAR(m.disturbance[0].FIT, expected, 1e-4);
  // RMSE of d - d_hat = 2 sin(delta/2) / sqrt(2).
  EXPECT_NEAR(m.disturbance[0].RMSE, 2.0 * std::sin(delta / 2.0) / std::sqrt(2.0), 1e-8);
}

TEST(Metrics, FitIsUndefinedForConstantDisturbance) {
  const auto d = [](double) { return 1.3; };
  const MetricTables m = run(1e-3, 100, zero, d, zero, zero);
  EXPECT_TRUE(std::isnan(m.disturbance[0].FIT));
}

TEST(Metrics, FitIsStableOnLargeOffset) {
  // d = 1e9 + sin t; the estimate misses 1% of the sine: FIT = 99 %. The naive
  // sum d^2 - n mean^2 loses every digit here; Welford's method does not.
  constexpr long long kN = 100000;
  const double dt = 20.0 * kPi / kN;
  const auto d = [](double t) { return 1e9 + std::sin(t); };
  const auto d_hat = [](double t) { return 1e9 + 0.99 * std::sin(t); };
  const MetricTables m = run(dt, kN, zero, d, d_hat, zero);
  EXPECT_NEAR(m.disturbance[0].FIT, 99.0, 1e-3);
}

TEST(Metrics, ControlTotalVariationEnergyAndMax) {
  // u = 0, 1, -1, 2: TV = 1 + 2 + 3 = 6; energy = dt (0/2 + 1 + 1 + 4/2) = 4 dt.
  constexpr double kDt = 0.5;
  const double sequence[] = {0.0, 1.0, -1.0, 2.0};
  const auto u = [&](long long k) { return sequence[k]; };
  const MetricTables m = run(kDt, 3, zero, zero, zero, u);
  for (const ControlMetrics& c : m.control) {
    EXPECT_DOUBLE_EQ(c.total_variation, 6.0);
    EXPECT_DOUBLE_EQ(c.energy, 4.0 * kDt);
    EXPECT_DOUBLE_EQ(c.max_abs, 2.0);
  }
}

TEST(Metrics, OneSampleHasNoIntegralAndTwoSamplesOneTrapezoid) {
  MetricsAccumulator one(0.1);
  one.add(0.0, filled(5.0), filled(0.0), filled(0.0), filled(5.0));
  EXPECT_EQ(one.finish().tracking[0].IAE, 0.0);
  MetricsAccumulator two(0.1);
  two.add(0.0, filled(5.0), filled(0.0), filled(0.0), filled(5.0));
  two.add(0.1, filled(5.0), filled(0.0), filled(0.0), filled(5.0));
  const MetricTables m = two.finish();
  EXPECT_DOUBLE_EQ(m.tracking[0].IAE, 0.5);
  EXPECT_DOUBLE_EQ(m.control[0].energy, 2.5);
  EXPECT_EQ(m.control[0].total_variation, 0.0);
}

}  // namespace
}  // namespace quadsim
