// SPEC §12.3 sensors and the §13 pieces, each checked against an analytic value or
// a run without the piece.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "quadsim/core/actuators.hpp"
#include "quadsim/core/command_filter.hpp"
#include "quadsim/core/metrics.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim {
namespace {

Scenario beyond_config(const std::string& name, const std::vector<std::string>& overrides = {}) {
  std::vector<io::Override> parsed;
  for (const std::string& text : overrides) parsed.push_back(io::parse_override(text));
  return io::load_scenario_file(std::string(QUADSIM_SOURCE_DIR) + "/configs/" + name + ".yaml",
                                parsed);
}

/// Keeps every sample of a run.
struct KeepAll final : Recorder {
  std::vector<Sample> samples;
  void record(const Sample& sample) override { samples.push_back(sample); }
};

RunResult run_all(const Scenario& scenario, KeepAll& recorder) {
  RunOptions options;
  options.every = 1;
  return simulate(scenario, options, &recorder);
}

MetricTables metrics_of(const Scenario& scenario) {
  RunOptions options;
  options.record = false;
  const RunResult result = simulate(scenario, options, nullptr);
  EXPECT_EQ(result.status, RunStatus::completed) << result.status_detail;
  return result.metrics;
}

// --- Sensors (SPEC §12.3) ---------------------------------------------------

TEST(Sensors, NoiseIsPairedAcrossControllerSettingsAndFollowsTheSeed) {
  const std::vector<std::string> short_run = {"simulation.duration=0.5"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.end(), short_run.begin(), short_run.end());
    return beyond_config("beyond/sensor_noise", more);
  };
  KeepAll a, same, other_gain, other_seed;
  run_all(with({}), a);
  run_all(with({}), same);
  run_all(with({"controller.k1=2.0"}), other_gain);
  run_all(with({"seed=2"}), other_seed);
  ASSERT_EQ(a.samples.size(), other_gain.samples.size());
  bool states_differ = false, noise_differs = false;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].measurement, same.samples[k].measurement);  // same seed: same bits
    for (std::size_t i = 0; i < kChannels; ++i) {
      const double q = a.samples[k].state[position_index(i)];
      const double q_other = other_gain.samples[k].state[position_index(i)];
      states_differ = states_differ || q != q_other;
      // y - q is b + sigma n (up to the quantization, absent on phi, theta, psi, z).
      if (i == 0 || i == 1 || i == 2 || i == 5) {
        EXPECT_NEAR(a.samples[k].measurement[i] - q,
                    other_gain.samples[k].measurement[i] - q_other, 1e-12);
      }
      noise_differs = noise_differs || a.samples[k].measurement[i] != other_seed.samples[k].measurement[i];
    }
  }
  EXPECT_TRUE(states_differ) << "the controller change should move the vehicle";
  EXPECT_TRUE(noise_differs) << "another seed should give another realisation";
}

TEST(Sensors, QuantizationAndBiasAreApplied) {
  KeepAll run;
  run_all(beyond_config("beyond/sensor_noise", {"simulation.duration=0.1",
                                                 "sensors.noise=0"}),
          run);
  for (const Sample& s : run.samples) {
    EXPECT_DOUBLE_EQ(s.measurement[3], 0.001 * std::round(s.state[position_index(3)] / 0.001));
    EXPECT_EQ(s.measurement[5], s.state[position_index(5)] + 0.01);
    EXPECT_EQ(s.measurement[0], s.state[position_index(0)]);
  }
}

// --- Rotors (SPEC §13.2) ----------------------------------------------------

TEST(Rotors, WithoutLagAndWithLimitsThatNeverBindMatchIdealActuators) {
  // The mixer's round trip differs from U by rounding; the linear ESO and tanh
  // switching keep that from flipping a sign of the discrete sliding regime (SPEC §6).
  const std::vector<std::string> common = {"simulation.duration=3", "controller.switching=tanh",
                                           "observer.kind=eso"};
  std::vector<std::string> rotors = common;
  rotors.insert(rotors.end(), {"actuators.model=rotors", "actuators.time_constant=0",
                               "actuators.max_speed=100000", "actuators.min_speed=0"});
  const MetricTables ideal = metrics_of(beyond_config("case3", common));
  const MetricTables mixed = metrics_of(beyond_config("case3", rotors));
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_NEAR(mixed.tracking[i].ISE, ideal.tracking[i].ISE, 1e-8 * ideal.tracking[i].ISE);
    EXPECT_NEAR(mixed.disturbance[i].FIT, ideal.disturbance[i].FIT, 1e-6);
  }
  EXPECT_TRUE(mixed.has_actuators);
  for (const ActuatorMetrics& rotor : mixed.actuators) EXPECT_EQ(rotor.saturated_time, 0.0);
}

TEST(Rotors, SpeedsStayWithinTheirLimits) {
  KeepAll run;
  run_all(beyond_config("beyond/rotors_saturation", {"simulation.duration=2"}), run);
  double highest = 0.0;
  for (const Sample& s : run.samples) {
    for (double w : s.rotor_speed) {
      EXPECT_GE(w, 0.0);
      EXPECT_LE(w, 700.0);
      highest = std::max(highest, w);
    }
  }
  EXPECT_GT(highest, 699.0) << "the scenario should drive a rotor into its limit";
}

TEST(Rotors, LagStepResponseIsOneMinusExponential) {
  ActuatorConfig config;
  config.time_constant = 0.02;
  const RotorSet rotors(config);
  const double dt = 1e-4, tau = config.time_constant;
  const RotorValues command = {500.0, 500.0, 500.0, 500.0};
  RotorValues w{};
  for (int k = 1; k <= 1000; ++k) {  // RK4 on tau dw = w_c - w
    const auto rate = [&](const RotorValues& at) { return rotors.lag_rate(command, at); };
    auto shifted = [&](const RotorValues& base, const RotorValues& slope, double h) {
      RotorValues out;
      for (std::size_t i = 0; i < kRotors; ++i) out[i] = base[i] + h * slope[i];
      return out;
    };
    const RotorValues k1 = rate(w), k2 = rate(shifted(w, k1, dt / 2)),
                      k3 = rate(shifted(w, k2, dt / 2)), k4 = rate(shifted(w, k3, dt));
    for (std::size_t i = 0; i < kRotors; ++i) {
      w[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    if (k % 100 == 0) {
      const double t = k * dt;
      EXPECT_NEAR(w[0], 500.0 * (1.0 - std::exp(-t / tau)), 1e-9) << "t = " << t;
    }
  }
}

TEST(Rotors, MixerRoundTripAndClampFlags) {
  ActuatorConfig config;
  config.max_speed = 600.0;
  for (RotorGeometry geometry : {RotorGeometry::plus, RotorGeometry::x}) {
    config.geometry = geometry;
    const RotorSet rotors(config);
    const MixedInputs hover = {13.734, 0.01, -0.02, 0.001};
    const RotorCommand command = rotors.command(hover);
    const MixedInputs back = rotors.applied(command.speed);
    for (std::size_t i = 0; i < kRotors; ++i) {
      EXPECT_NEAR(back[i], hover[i], 1e-12);
      EXPECT_FALSE(rotors.clamped(command)[i]);
    }
    const RotorCommand too_much = rotors.command({40.0, 0.0, 0.0, 0.0});  // 10 N a rotor
    for (std::size_t i = 0; i < kRotors; ++i) {
      EXPECT_TRUE(rotors.clamped(too_much)[i]);
      EXPECT_EQ(too_much.speed[i], 600.0);
    }
  }
  // Below the lower limit (a negative thrust too), and NaN passed through unclamped.
  config.min_speed = 50.0;
  const RotorSet limited(config);
  const RotorCommand too_little = limited.command({-1.0, 0.0, 0.0, 0.0});
  for (std::size_t i = 0; i < kRotors; ++i) {
    EXPECT_TRUE(limited.clamped(too_little)[i]);
    EXPECT_EQ(too_little.speed[i], 50.0);
  }
  const RotorCommand undefined =
      limited.command({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0});
  for (std::size_t i = 0; i < kRotors; ++i) {
    EXPECT_FALSE(limited.clamped(undefined)[i]);
    EXPECT_TRUE(std::isnan(undefined.speed[i]));
  }
}

TEST(Rotors, SaturatedTimeIsTheTrapezoidOfTheClampIndicator) {
  // Samples 0..10 at dt = 0.1; rotor 1 clamped at samples 2..5, rotor 2 at 0 and 10.
  ActuatorMetricsAccumulator acc(0.1);
  for (int k = 0; k <= 10; ++k) {
    acc.add({k >= 2 && k <= 5, k == 0 || k == 10, false, true}, {1.0 * k, 2.0, 3.0, 4.0});
  }
  const auto table = acc.finish();
  EXPECT_NEAR(table[0].saturated_time, 0.4, 1e-15);  // 0.1 (4 - (0 + 0) / 2)
  EXPECT_NEAR(table[1].saturated_time, 0.1, 1e-15);  // 0.1 (2 - (1 + 1)/2)
  EXPECT_NEAR(table[2].saturated_time, 0.0, 1e-15);
  EXPECT_NEAR(table[3].saturated_time, 1.0, 1e-15);  // always clamped: the whole 1 s
  EXPECT_EQ(table[0].max_speed, 10.0);
  EXPECT_DOUBLE_EQ(table[0].mean_speed, 5.0);
}

// --- Sampled controller (SPEC §13.3) -----------------------------------------

TEST(Sampled, InputIsHeldBetweenSamples) {
  KeepAll run;
  run_all(beyond_config("beyond/sampled_control", {"simulation.duration=0.1"}), run);
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const std::size_t sample_start = k - k % 10;  // Ts = 10 dt
    EXPECT_EQ(run.samples[k].control, run.samples[sample_start].control) << "k = " << k;
    EXPECT_EQ(run.samples[k].disturbance_estimate, run.samples[sample_start].disturbance_estimate);
  }
  EXPECT_NE(run.samples[10].control, run.samples[9].control);
}

TEST(Sampled, SampleTimeEqualToDtIsCloseToContinuous) {
  // The linear ESO and tanh switching: no discrete sliding regime whose ripple
  // depends on the integrator (the sampled observer is forward Euler, SPEC §13.3).
  const std::vector<std::string> common = {"simulation.duration=5", "controller.switching=tanh",
                                           "observer.kind=eso"};
  std::vector<std::string> sampled = common;
  sampled.push_back("controller.sample_time=1e-4");
  const MetricTables continuous = metrics_of(beyond_config("case3", common));
  const MetricTables at_dt = metrics_of(beyond_config("case3", sampled));
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_NEAR(at_dt.tracking[i].ISE, continuous.tracking[i].ISE, 0.02 * continuous.tracking[i].ISE)
        << kChannelNames[i];
    EXPECT_NEAR(at_dt.disturbance[i].FIT, continuous.disturbance[i].FIT, 0.5) << kChannelNames[i];
  }
}

TEST(CommandFilter, ZeroOrderHoldStepMatchesTheFinelyIntegratedOde) {
  const CommandFilter filter(40.0);
  const double command = 0.3, ts = 5e-3;
  FilterState exact{0.1, -0.5};
  FilterState fine = exact;
  for (int step = 0; step < 20; ++step) {
    exact = filter.zero_order_hold_step(exact, command, ts);
    const int substeps = 5000;
    const double h = ts / substeps;
    for (int j = 0; j < substeps; ++j) {  // RK4 on (a, da)
      const auto rate = [&](const FilterState& s) {
        return FilterState{s.rate, filter.acceleration(s, command)};
      };
      const auto add = [](const FilterState& s, const FilterState& d, double k) {
        return FilterState{s.value + k * d.value, s.rate + k * d.rate};
      };
      const FilterState k1 = rate(fine), k2 = rate(add(fine, k1, h / 2)),
                        k3 = rate(add(fine, k2, h / 2)), k4 = rate(add(fine, k3, h));
      fine.value += h / 6 * (k1.value + 2 * k2.value + 2 * k3.value + k4.value);
      fine.rate += h / 6 * (k1.rate + 2 * k2.rate + 2 * k3.rate + k4.rate);
    }
    EXPECT_NEAR(exact.value, fine.value, 1e-12);
    EXPECT_NEAR(exact.rate, fine.rate, 1e-10);
  }
}

// --- Model mismatch (SPEC §13.4) ---------------------------------------------

TEST(ControllerModel, EqualToTheVehicleIsBitIdenticalToNoModel) {
  const MetricTables none = metrics_of(beyond_config("case3", {"simulation.duration=2"}));
  const MetricTables same = metrics_of(beyond_config(
      "case3", {"simulation.duration=2", "controller.model.mass=1.4",
                "controller.model.inertia=[0.0116, 0.0116, 0.0232]",
                "controller.model.arm_length=1.0", "controller.model.gravity=9.81"}));
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_EQ(same.tracking[i].ISE, none.tracking[i].ISE);
    EXPECT_EQ(same.disturbance[i].FIT, none.disturbance[i].FIT);
    EXPECT_EQ(same.disturbance[i].FIT_lumped, none.disturbance[i].FIT);
  }
}

TEST(ControllerModel, TheObserverEstimatesTheLumpedDisturbance) {
  const MetricTables heavy = metrics_of(beyond_config("beyond/mass_mismatch"));
  // 30 % more mass: d_hat_z carries the missing thrust, so FIT against d falls
  // far below FIT against delta (SPEC §13.7).
  EXPECT_LT(heavy.disturbance[5].FIT, 0.0);
  EXPECT_GT(heavy.disturbance[5].FIT_lumped, 70.0);
  EXPECT_EQ(heavy.disturbance[0].FIT, heavy.disturbance[0].FIT_lumped);  // phi: no mass in f
}

// --- Attitude mode (SPEC §5.4, §13.1) ----------------------------------------

TEST(AttitudeMode, FliesTheHelixWithAndWithoutCompensation) {
  const MetricTables with = metrics_of(beyond_config("beyond/helix_attitude"));
  const MetricTables without =
      metrics_of(beyond_config("beyond/helix_attitude", {"controller.compensation=false"}));
  // Position errors at t = T below 1 cm with compensation, 25 cm without (k1 = 1
  // is below the disturbance amplitude 1.3).
  for (std::size_t i = 3; i < kChannels; ++i) {
    EXPECT_LT(with.tracking[i].final_abs, 0.01) << kChannelNames[i];
    EXPECT_LT(without.tracking[i].final_abs, 0.25) << kChannelNames[i];
    EXPECT_LT(with.tracking[i].ISE, without.tracking[i].ISE) << kChannelNames[i];
  }
}

// --- ESO (SPEC §13.5) --------------------------------------------------------

TEST(Eso, ConvergesOnAConstantDisturbanceAtTheRateOfItsBandwidth) {
  // x channel: f does not depend on v, so the estimation error is exactly linear
  // with the triple pole -w_o: e_d(t) = -d (1 + w t + (w t)^2 / 2) e^{-w t}.
  const double w = 20.0, d = 0.8;
  KeepAll run;
  run_all(beyond_config("case3", {"simulation.duration=1", "observer.kind=eso",
                                  "observer.bandwidth=20", "disturbance.x={offset: 0.8}"}),
          run);
  for (const Sample& s : run.samples) {
    if (s.step % 500 != 0) continue;
    const double wt = w * s.time;
    const double expected = d * (1.0 - (1.0 + wt + wt * wt / 2.0) * std::exp(-wt));
    EXPECT_NEAR(s.disturbance_estimate[3], expected, 1e-6) << "t = " << s.time;
  }
}

// --- Everything at once --------------------------------------------------------

TEST(Composition, AttitudeRotorsSampledMismatchAndNoiseInOneRun) {
  KeepAll run;
  const RunResult result = run_all(beyond_config("beyond/everything", {"simulation.duration=5"}), run);
  ASSERT_EQ(result.status, RunStatus::completed) << result.status_detail;
  EXPECT_TRUE(result.metrics.has_actuators);
  for (std::size_t i = 3; i < kChannels; ++i) {
    EXPECT_LT(result.metrics.tracking[i].final_abs, 0.3) << kChannelNames[i];
  }
  for (const Sample& s : run.samples) {
    for (double w : s.rotor_speed) EXPECT_LE(w, 1000.0);
  }
}

}  // namespace
}  // namespace quadsim
