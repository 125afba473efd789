// Metrics (SPEC §7) on signals whose integrals are known in closed form.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "quadsim/core/metrics.hpp"
#include "quadsim/core/simd.hpp"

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

/// Every value of the tables, as bit patterns (NaN included).
std::vector<std::uint64_t> bits_of(const MetricTables& m) {
  std::vector<std::uint64_t> out;
  const auto put = [&](double x) { out.push_back(std::bit_cast<std::uint64_t>(x)); };
  for (const TrackingMetrics& tr : m.tracking) {
    for (double x : {tr.ISE, tr.IAE, tr.ITAE, tr.RMSE, tr.max_abs, tr.final_abs}) put(x);
  }
  for (const DisturbanceMetrics& di : m.disturbance) {
    for (double x : {di.FIT, di.RMSE, di.FIT_lumped, di.RMSE_lumped}) put(x);
  }
  for (const ControlMetrics& c : m.control) {
    for (double x : {c.total_variation, c.energy, c.max_abs}) put(x);
  }
  return out;
}

/// Scenario k's sample s: signals that differ by lane, channel and sample, an
/// offset d for Welford, and lane 2's e going NaN at sample 11 (a diverged
/// lane computes on) so that its sums carry it.
struct LaneSample {
  double t;
  PerChannel e, d, d_hat, lumped;
  Inputs u;
};
LaneSample lane_sample(std::size_t k, long long s, double dt) {
  LaneSample x;
  x.t = static_cast<double>(s) * dt;
  const double a = static_cast<double>(s) * 0.37 + static_cast<double>(k);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const double b = a + static_cast<double>(i);
    x.e[i] = (1.0 + static_cast<double>(k)) * std::sin(b);
    x.d[i] = 1e3 * static_cast<double>(k) + std::cos(0.5 * b);
    x.d_hat[i] = x.d[i] - 0.1 * std::sin(1.7 * b);
    x.lumped[i] = x.d[i] + 0.01 * std::cos(b);
  }
  if (k == 2 && s >= 11) x.e[3] = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < kInputs; ++j) x.u[j] = std::sin(2.3 * a + static_cast<double>(j));
  return x;
}

/// A lane type's accumulator, which folds its samples a block at a time,
/// against single runs, which fold each sample as it comes: lane(k) equals
/// scenario k's single run bit for bit after any number of samples, at a block's
/// end or within one, and adding goes on after lane(k) as before it.
template <class T>
void expect_lanes_equal_single_runs(bool lumped_is_disturbance) {
  constexpr std::size_t kLanes = simd::kLaneCount<T>;
  constexpr std::size_t kBlock = MetricsAccumulatorOf<T>::kBlock;
  static_assert(kBlock > 1);
  constexpr double kDt = 1e-2;
  MetricsAccumulatorOf<T> lanes(kDt, lumped_is_disturbance);
  std::vector<MetricsAccumulator> singles(kLanes, MetricsAccumulator(kDt, lumped_is_disturbance));
  const long long last = 3 * static_cast<long long>(kBlock) + 2;
  for (long long s = 0; s <= last; ++s) {
    PerChannelOf<T> e, d, d_hat, lumped;
    InputsOf<T> u;
    for (std::size_t k = 0; k < kLanes; ++k) {
      const LaneSample x = lane_sample(k, s, kDt);
      for (std::size_t i = 0; i < kChannels; ++i) {
        simd::set_lane(e[i], k, x.e[i]);
        simd::set_lane(d[i], k, x.d[i]);
        simd::set_lane(d_hat[i], k, x.d_hat[i]);
        simd::set_lane(lumped[i], k, x.lumped[i]);
      }
      for (std::size_t j = 0; j < kInputs; ++j) simd::set_lane(u[j], k, x.u[j]);
      singles[k].add(x.t, x.e, x.d, x.d_hat, x.u, x.lumped);
    }
    const double t = static_cast<double>(s) * kDt;
    lanes.add(t, e, d, d_hat, u, lumped);
    // Every count from 1 to three blocks and two samples: within a block, at its end.
    for (std::size_t k = 0; k < kLanes; ++k) {
      ASSERT_EQ(bits_of(lanes.lane(k).finish()), bits_of(singles[k].finish()))
          << "lane " << k << " after " << s + 1 << " samples";
    }
  }
  // The tables are not all alike: the lanes' samples differ, delta's from d's.
  const MetricTables end = lanes.lane(1).finish();
  EXPECT_NE(bits_of(end), bits_of(lanes.lane(0).finish()));
  EXPECT_EQ(lumped_is_disturbance, end.disturbance[0].FIT == end.disturbance[0].FIT_lumped);
  EXPECT_TRUE(std::isnan(lanes.lane(2).finish().tracking[3].ISE));
}

TEST(Metrics, FourLanesInBlocksEqualTheirSingleRunsBitForBit) {
  expect_lanes_equal_single_runs<simd::Lanes<4>>(true);
  expect_lanes_equal_single_runs<simd::Lanes<4>>(false);
}

TEST(Metrics, EightLanesInBlocksEqualTheirSingleRunsBitForBit) {
  expect_lanes_equal_single_runs<simd::Lanes<8>>(true);
  expect_lanes_equal_single_runs<simd::Lanes<8>>(false);
}

/// The same for the actuator table: rotor r of lane k clamped at every third
/// sample from its own offset, its speed a sine of its own phase.
template <class T>
void expect_actuator_lanes_equal_single_runs() {
  constexpr std::size_t kLanes = simd::kLaneCount<T>;
  constexpr std::size_t kBlock = ActuatorMetricsAccumulatorOf<T>::kBlock;
  static_assert(kBlock > 1);
  ActuatorMetricsAccumulatorOf<T> lanes(1e-2);
  std::vector<ActuatorMetricsAccumulator> singles(kLanes, ActuatorMetricsAccumulator(1e-2));
  const auto bits = [](const std::array<ActuatorMetrics, 4>& table) {
    std::vector<std::uint64_t> out;
    for (const ActuatorMetrics& a : table) {
      for (double x : {a.saturated_time, a.max_speed, a.mean_speed}) {
        out.push_back(std::bit_cast<std::uint64_t>(x));
      }
    }
    return out;
  };
  const long long last = 3 * static_cast<long long>(kBlock) + 2;
  for (long long s = 0; s <= last; ++s) {
    std::array<simd::MaskOf<T>, 4> clamped{};
    std::array<T, 4> speed{};
    for (std::size_t k = 0; k < kLanes; ++k) {
      std::array<bool, 4> one_clamped{};
      std::array<double, 4> one_speed{};
      for (std::size_t r = 0; r < 4; ++r) {
        one_clamped[r] = (static_cast<std::size_t>(s) + k + r) % 3 == 0;
        one_speed[r] = 400.0 + 50.0 * std::sin(0.3 * static_cast<double>(s + 1) *
                                                 static_cast<double>(k + r + 1));
        clamped[r][k] = one_clamped[r] ? -1 : 0;
        simd::set_lane(speed[r], k, one_speed[r]);
      }
      singles[k].add(one_clamped, one_speed);
    }
    lanes.add(clamped, speed);
    for (std::size_t k = 0; k < kLanes; ++k) {
      ASSERT_EQ(bits(lanes.lane(k).finish()), bits(singles[k].finish()))
          << "lane " << k << " after " << s + 1 << " samples";
    }
  }
  const auto end = lanes.lane(1).finish();
  EXPECT_GT(end[0].saturated_time, 0.0);
  EXPECT_NE(bits(end), bits(lanes.lane(0).finish()));
}

TEST(Metrics, ActuatorLanesInBlocksEqualTheirSingleRunsBitForBit) {
  expect_actuator_lanes_equal_single_runs<simd::Lanes<4>>();
  expect_actuator_lanes_equal_single_runs<simd::Lanes<8>>();
}

}  // namespace
}  // namespace quadsim
