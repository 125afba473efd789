// Controller, observer and the simulation loop (SPEC §3, §5, §6) on small
// problems with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/controller.hpp"
#include "quadsim/core/integrator.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/simulation.hpp"

namespace quadsim {
namespace {

constexpr double kDt = 1e-4;

Scenario named_scenario() {
  Scenario s;
  s.name = "test";
  return s;
}

TEST(Controller, HoverWithZeroErrorGivesHoverThrustAndNoTorque) {
  // GIVEN the vehicle at rest on a zero reference with no disturbance estimate
  const VehicleConfig vehicle;
  const VehicleModel model = VehicleModel::from_config(vehicle);
  for (Switching switching : {Switching::sign, Switching::tanh, Switching::sat}) {
    ControllerConfig config;
    config.switching = switching;
    const SlidingModeController controller(config, model);
    Inputs u{};
    PerChannel s{};
    // WHEN the law is evaluated
    const ControlFailure failure =
        controller.compute(PerChannel{}, PerChannel{}, PerChannel{}, Exogenous{}, 1.0, u, s);
    // THEN thrust is m g and torques and horizontal inputs are zero
    ASSERT_EQ(failure, ControlFailure::none);
    EXPECT_DOUBLE_EQ(u[kU1], vehicle.mass * vehicle.gravity);
    for (std::size_t j = kU2; j < kInputs; ++j) EXPECT_EQ(u[j], 0.0) << kInputNames[j];
    for (double si : s) EXPECT_EQ(si, 0.0);
  }
}

TEST(Controller, CompensationSubtractsDisturbanceEstimate) {
  const VehicleConfig vehicle;
  const VehicleModel model = VehicleModel::from_config(vehicle);
  PerChannel d_hat{};
  d_hat[5] = 0.5;  // z
  d_hat[0] = 0.2;  // phi
  for (bool compensation : {true, false}) {
    ControllerConfig config;
    config.compensation = compensation;
    const SlidingModeController controller(config, model);
    Inputs u{};
    PerChannel s{};
    ASSERT_EQ(controller.compute(PerChannel{}, PerChannel{}, d_hat, Exogenous{}, 1.0, u, s),
              ControlFailure::none);
    const double w = compensation ? 1.0 : 0.0;
    EXPECT_DOUBLE_EQ(u[kU1], vehicle.mass * (vehicle.gravity - w * 0.5));
    EXPECT_DOUBLE_EQ(u[kU2], -w * 0.2 / model.input_gain[0]);
  }
}

TEST(Controller, SurfaceAndReachingLawMatchSpec) {
  // One channel by hand: e1 = q - r, e2 = v - dr, s = e2 + c e1,
  // a = ddr - c e2 - k1 sigma(s) - k2 s (SPEC §5.1), seen through z: U1 = m (a + g).
  const VehicleConfig vehicle;
  const VehicleModel model = VehicleModel::from_config(vehicle);
  ControllerConfig config;
  config.lambda[5] = 2.0;
  config.k1[5] = 0.7;
  config.k2[5] = 1.5;
  config.switching = Switching::tanh;
  config.boundary_layer = 0.1;
  const SlidingModeController controller(config, model);
  PerChannel q{}, v{};
  q[5] = 0.3;
  v[5] = -0.1;
  Exogenous exo;
  exo.reference[5] = 0.2;
  exo.reference_rate[5] = 0.5;
  exo.reference_acceleration[5] = 0.05;
  Inputs u{};
  PerChannel s{};
  ASSERT_EQ(controller.compute(q, v, PerChannel{}, exo, 1.0, u, s), ControlFailure::none);
  const double e1 = 0.1, e2 = -0.6, surface = e2 + 2.0 * e1;
  const double a = 0.05 - 2.0 * e2 - 0.7 * std::tanh(surface / 0.1) - 1.5 * surface;
  EXPECT_NEAR(s[5], surface, 1e-15);
  EXPECT_NEAR(u[kU1], vehicle.mass * (a + vehicle.gravity), 1e-12);
}

TEST(Controller, ReportsSingularAttitudeAndVanishingThrust) {
  const VehicleModel model = VehicleModel::from_config(VehicleConfig{});
  const SlidingModeController controller(ControllerConfig{}, model);
  Inputs u{};
  PerChannel s{};
  EXPECT_EQ(controller.compute(PerChannel{}, PerChannel{}, PerChannel{}, Exogenous{}, 1e-7, u, s),
            ControlFailure::singular_attitude);
  Exogenous falling;  // reference acceleration -g cancels gravity: U1 = 0
  falling.reference_acceleration[5] = -VehicleConfig{}.gravity;
  EXPECT_EQ(controller.compute(PerChannel{}, PerChannel{}, PerChannel{}, falling, 1.0, u, s),
            ControlFailure::zero_thrust);
}

/// A single channel q'' = d(t) watched by the super-twisting observer, started
/// with a velocity error of 0.3; sampled every 100 steps.
struct ObserverTrace {
  std::vector<double> time, position_error, velocity_error, estimate;

  double max_abs_after(const std::vector<double>& values, double t0) const {
    double worst = 0.0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (time[i] >= t0) worst = std::max(worst, std::abs(values[i]));
    }
    return worst;
  }
  /// RMS of estimate - target(t) over t >= t0.
  template <class F>
  double estimate_rms_after(F target, double t0) const {
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (time[i] < t0) continue;
      const double e = estimate[i] - target(time[i]);
      sum += e * e;
      ++count;
    }
    return std::sqrt(sum / count);
  }
};

template <class D>
ObserverTrace run_observer(D disturbance, double t_end) {
  using State = Eigen::Matrix<double, 5, 1>;  // q, v, q_hat, v_hat, d_hat
  const ObserverGains gains{16.0, 8.0, 1.0 / 0.065};
  State x;
  x << 0.0, 0.3, 0.0, 0.0, 0.0;
  Rk4Workspace<State> workspace;
  ObserverTrace trace;
  const auto n = static_cast<long long>(std::llround(t_end / kDt));
  for (long long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * kDt;
    if (k % 100 == 0) {
      trace.time.push_back(t);
      trace.position_error.push_back(x[0] - x[2]);
      trace.velocity_error.push_back(x[1] - x[3]);
      trace.estimate.push_back(x[4]);
    }
    const auto rhs = [&](StagePoint point, const State& s, State& dx) {
      const ObserverRates r = super_twisting_rates(gains, s[0], s[2], s[3], s[4], 0.0);
      dx << s[1], disturbance(stage_time(t, kDt, point)), r.position_estimate,
          r.velocity_estimate, r.disturbance_estimate;
      return true;
    };
    State k1;
    rhs(StagePoint::start, x, k1);
    rk4_step(rhs, x, k1, kDt, workspace);
  }
  return trace;
}

// In discrete time the sliding is exact only to the step's accuracy: position
// error ~ alpha dt^2 (8e-8 here), velocity error ~ alpha dt (8e-4); the bounds
// allow a small multiple of that, far below the initial errors (0.3).
constexpr double kPositionAccuracy = 1e-6;
constexpr double kVelocityAccuracy = 1e-2;

TEST(Observer, ConvergesInFiniteTimeOnConstantDisturbance) {
  // d = 2 < alpha = 8: the estimation errors reach the discrete sliding accuracy
  // in finite time and d_hat follows the filter 2 (1 - exp(-t/tau)).
  constexpr double kD = 2.0, kTau = 0.065;
  const ObserverTrace trace = run_observer([](double) { return kD; }, 3.0);
  EXPECT_GT(std::abs(trace.velocity_error[1]), 0.1);  // t = 0.01 s: not yet
  EXPECT_LT(trace.max_abs_after(trace.position_error, 0.5), kPositionAccuracy);
  EXPECT_LT(trace.max_abs_after(trace.velocity_error, 0.5), kVelocityAccuracy);
  // The reaching phase charges the filter; 1 s = 15 tau later that has decayed.
  const auto filtered = [](double t) { return kD * (1.0 - std::exp(-t / kTau)); };
  EXPECT_LT(trace.estimate_rms_after(filtered, 1.0), 0.01);
  EXPECT_NEAR(trace.estimate.back(), kD, 0.02);
}

TEST(Observer, DisturbanceEstimateTracksSineWithFilterLag) {
  // d = 1.3 sin(0.5 t): d_hat is d through 1/(tau s + 1), i.e. amplitude
  // 1.3 / sqrt(1 + (w tau)^2) and phase lag atan(w tau), plus a decaying term.
  constexpr double kA = 1.3, kW = 0.5, kTau = 0.065;
  const auto d = [](double t) { return kA * std::sin(kW * t); };
  const auto filtered = [](double t) {
    const double g = kA / (1.0 + kW * kW * kTau * kTau);
    return g * (std::sin(kW * t) - kW * kTau * std::cos(kW * t)) +
           g * kW * kTau * std::exp(-t / kTau);
  };
  const ObserverTrace trace = run_observer(d, 15.0);
  EXPECT_LT(trace.max_abs_after(trace.position_error, 0.5), kPositionAccuracy);
  EXPECT_LT(trace.max_abs_after(trace.velocity_error, 0.5), kVelocityAccuracy);
  // d_hat matches the lagged filter output, not d itself: the lag alone is an
  // RMS error of w tau A / sqrt(2) ~ 0.030.
  EXPECT_LT(trace.estimate_rms_after(filtered, 1.0), 0.01);
  EXPECT_NEAR(trace.estimate_rms_after(d, 1.0), kW * kTau * kA / std::sqrt(2.0), 0.005);
}

// --- the simulation loop -------------------------------------------------------

struct CountingRecorder final : Recorder {
  std::vector<long long> steps;
  std::vector<Sample> samples;
  void record(const Sample& sample) override {
    steps.push_back(sample.step);
    samples.push_back(sample);
  }
};

Scenario short_disturbed_scenario() {
  Scenario s = named_scenario();
  s.simulation.duration = 0.1;
  s.reference[3].sines = {{1.0, 1.0, 0.0}};
  for (Signal& d : s.disturbance) d.sines = {{1.3, 0.5, 0.0}};
  return s;
}

TEST(Simulation, RecordsEveryNthSampleAndTheLast) {
  const Scenario s = short_disturbed_scenario();  // N = 1000
  CountingRecorder recorder;
  RunOptions options;
  options.every = 300;
  const RunResult result = simulate(s, options, &recorder);
  ASSERT_EQ(result.status, RunStatus::completed);
  EXPECT_EQ(recorder.steps, (std::vector<long long>{0, 300, 600, 900, 1000}));
  EXPECT_DOUBLE_EQ(recorder.samples.back().time, 1000 * 1e-4);
  EXPECT_EQ(result.steps_completed, 1000);
}

TEST(Simulation, MetricsUseEveryStepWhateverIsStored) {
  const Scenario s = short_disturbed_scenario();
  const auto tables_with = [&](int every, bool record) {
    CountingRecorder recorder;
    RunOptions options;
    options.every = every;
    options.record = record;
    return simulate(s, options, &recorder).metrics;
  };
  const MetricTables full = tables_with(1, true);
  for (const MetricTables& other : {tables_with(7, true), tables_with(10, false)}) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      EXPECT_EQ(full.tracking[i].ISE, other.tracking[i].ISE);
      EXPECT_EQ(full.disturbance[i].FIT, other.disturbance[i].FIT);
      EXPECT_EQ(full.control[i].total_variation, other.control[i].total_variation);
    }
  }
}

TEST(Simulation, RecordedSampleMatchesStateAndSignals) {
  Scenario s = short_disturbed_scenario();
  s.initial_state[position_index(3)] = 0.5;  // x(0) = 0.5
  CountingRecorder recorder;
  simulate(s, RunOptions{}, &recorder);
  const Sample& first = recorder.samples.front();
  EXPECT_EQ(first.state[position_index(3)], 0.5);
  EXPECT_EQ(first.estimate[position_index(3)], 0.5);  // observer.initial: measured
  EXPECT_DOUBLE_EQ(first.reference[3 * 3 + 1], 1.0);  // d/dt sin t at 0
  const Sample& last = recorder.samples.back();
  EXPECT_DOUBLE_EQ(last.disturbance[0], 1.3 * std::sin(0.5 * 0.1));
}

TEST(Simulation, IsBitForBitDeterministic) {
  const Scenario s = short_disturbed_scenario();
  const RunResult a = simulate(s, RunOptions{}, nullptr);
  const RunResult b = simulate(s, RunOptions{}, nullptr);
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_EQ(a.metrics.tracking[i].ITAE, b.metrics.tracking[i].ITAE);
    EXPECT_EQ(a.metrics.control[i].energy, b.metrics.control[i].energy);
  }
}

TEST(Simulation, DivergenceEndsTheRunWithTimeAndReason) {
  // GIVEN no feedback at all and a constant roll acceleration of 50 rad/s^2,
  // phi = 25 t^2 reaches pi/2 at t = sqrt(pi/50) ~ 0.2507 s
  Scenario s = named_scenario();
  s.simulation.duration = 1.0;
  s.controller.lambda = s.controller.k1 = s.controller.k2 = filled(0.0);
  s.controller.compensation = false;
  s.disturbance[0].offset = 50.0;
  CountingRecorder recorder;
  RunOptions options;
  options.every = 1000;
  // WHEN it runs
  const RunResult result = simulate(s, options, &recorder);
  // THEN it stops there as diverged, says why, and keeps what it had
  EXPECT_EQ(result.status, RunStatus::diverged);
  EXPECT_NE(result.status_detail.find("cos(phi) cos(theta)"), std::string::npos)
      << result.status_detail;
  EXPECT_NEAR(result.end_time, std::sqrt(std::acos(-1.0) / 50.0), 2e-3);
  ASSERT_FALSE(recorder.steps.empty());
  EXPECT_EQ(recorder.steps.back(), result.steps_completed);  // the last good sample
  for (const Sample& sample : recorder.samples) {
    for (double value : sample.control) EXPECT_TRUE(std::isfinite(value));
  }
}

TEST(Simulation, StateBeyondBoundIsDivergence) {
  // An unbounded ramp disturbance on x with the controller unable to act (k = 0,
  // no compensation): x passes 1e6 well before the end.
  Scenario s = named_scenario();
  s.simulation.duration = 2.0;
  s.controller.lambda = s.controller.k1 = s.controller.k2 = filled(0.0);
  s.controller.compensation = false;
  s.disturbance[3].offset = 1e7;
  const RunResult result = simulate(s, RunOptions{}, nullptr);
  EXPECT_EQ(result.status, RunStatus::diverged);
  EXPECT_NE(result.status_detail.find("exceeds 1e+06"), std::string::npos) << result.status_detail;
  EXPECT_LT(result.end_time, 1.0);
}

TEST(ClosedLoop, AsPrintedCouplingCancelsRollAndPitchCoupling) {
  // With Ixx = Iyy, a1 = -1 and a2 = 1, so the paper's added +1 / -1 cancel them.
  VehicleConfig vehicle;
  vehicle.coupling = Coupling::as_printed;
  const VehicleModel model = VehicleModel::from_config(vehicle);
  EXPECT_DOUBLE_EQ(model.coupling[0], 0.0);
  EXPECT_DOUBLE_EQ(model.coupling[1], 0.0);
  EXPECT_DOUBLE_EQ(model.coupling[2], 1.0);
  const VehicleModel rigid = VehicleModel::from_config(VehicleConfig{});
  EXPECT_DOUBLE_EQ(rigid.coupling[0], -1.0);
  EXPECT_DOUBLE_EQ(rigid.coupling[1], 1.0);
  EXPECT_DOUBLE_EQ(rigid.coupling[2], 0.0);
}

}  // namespace
}  // namespace quadsim
