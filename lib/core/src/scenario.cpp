#include "quadsim/core/scenario.hpp"

#include <fmt/format.h>

#include <cmath>

namespace quadsim {

namespace {

/// Throws ConfigError at `path` unless `ok`; the message gives the value and rule,
/// e.g. "controller.k1.phi = -1 must be >= 0".
void require(bool ok, const std::string& path, double value, std::string_view rule) {
  if (!ok) throw ConfigError(path, fmt::format("{} = {} {}", path, value, rule));
}

void require_finite(const std::string& path, double value) {
  require(std::isfinite(value), path, value, "must be a finite number");
}

void require_positive(const std::string& path, double value) {
  require_finite(path, value);
  require(value > 0.0, path, value, "must be > 0");
}

void require_non_negative(const std::string& path, double value) {
  require_finite(path, value);
  require(value >= 0.0, path, value, "must be >= 0");
}

void require_per_channel_non_negative(const std::string& key, const PerChannel& values) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    require_non_negative(fmt::format("{}.{}", key, kChannelNames[i]), values[i]);
  }
}

void require_signal_finite(const std::string& key, const Signal& signal) {
  require_finite(key + ".offset", signal.offset);
  require_finite(key + ".slope", signal.slope);
  for (std::size_t k = 0; k < signal.sines.size(); ++k) {
    const SineTerm& sine = signal.sines[k];
    const std::string prefix = fmt::format("{}.sines.{}", key, k);
    require_finite(prefix + ".amplitude", sine.amplitude);
    require_finite(prefix + ".omega", sine.omega);
    require_finite(prefix + ".phase", sine.phase);
  }
}

bool is_valid_name(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '+' || c == '-';
    if (!ok) return false;
  }
  return name != "." && name != "..";
}

}  // namespace

long long Scenario::steps() const {
  return std::llround(simulation.duration / simulation.dt);
}

long long Scenario::trajectory_rows() const {
  const long long n = steps();
  return n / output.every + 1 + (n % output.every != 0 ? 1 : 0);
}

std::string Scenario::output_file() const {
  return output.file.empty() ? fmt::format("results/{}.h5", name) : output.file;
}

void validate(const Scenario& s) {
  if (!is_valid_name(s.name)) {
    throw ConfigError("name", fmt::format("name '{}' must be non-empty and use only letters, "
                                          "digits and _ . + - (it names the output file)",
                                          s.name));
  }

  const SimulationConfig& sim = s.simulation;
  require_positive("simulation.duration", sim.duration);
  require_positive("simulation.dt", sim.dt);
  // SPEC §6: T/dt must be an integer to within 1e-9 relative.
  const double ratio = sim.duration / sim.dt;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || std::round(ratio) < 1.0) {
    throw ConfigError("simulation.dt",
                      fmt::format("simulation.dt = {} does not divide simulation.duration = {} "
                                  "(T/dt = {:.12g} is not an integer)",
                                  sim.dt, sim.duration, ratio));
  }

  const VehicleConfig& v = s.vehicle;
  require_positive("vehicle.mass", v.mass);
  require_non_negative("vehicle.gravity", v.gravity);
  for (std::size_t i = 0; i < 3; ++i) {
    require_positive(fmt::format("vehicle.inertia.{}", i), v.inertia[i]);
  }
  require_positive("vehicle.arm_length", v.arm_length);
  if (v.horizontal == HorizontalMode::attitude) {
    throw ConfigError("vehicle.horizontal",
                      "vehicle.horizontal = 'attitude' is not supported yet (only 'virtual')");
  }

  for (std::size_t i = 0; i < kPlantStates; ++i) {
    const std::string_view channel = kChannelNames[i / 2];
    require_finite(fmt::format("initial_state.{}{}", i % 2 == 0 ? "" : "d", channel),
                   s.initial_state[i]);
  }
  for (std::size_t i = 0; i < kChannels; ++i) {
    require_signal_finite(fmt::format("reference.{}", kChannelNames[i]), s.reference[i]);
    require_signal_finite(fmt::format("disturbance.{}", kChannelNames[i]), s.disturbance[i]);
  }

  const ControllerConfig& c = s.controller;
  require_per_channel_non_negative("controller.lambda", c.lambda);
  require_per_channel_non_negative("controller.k1", c.k1);
  require_per_channel_non_negative("controller.k2", c.k2);
  require_positive("controller.boundary_layer", c.boundary_layer);

  const ObserverConfig& o = s.observer;
  require_per_channel_non_negative("observer.lambda", o.lambda);
  require_per_channel_non_negative("observer.alpha", o.alpha);
  require_finite("observer.filter_tau", o.filter_tau);
  // The paper requires tau > dt for the injection filter (SPEC §3).
  if (!(o.filter_tau > sim.dt)) {
    throw ConfigError("observer.filter_tau",
                      fmt::format("observer.filter_tau = {} must be > simulation.dt = {}",
                                  o.filter_tau, sim.dt));
  }

  if (s.output.every < 1) {
    throw ConfigError("output.every",
                      fmt::format("output.every = {} must be >= 1", s.output.every));
  }
}

double amplitude_bound(const Signal& signal, double duration) {
  double bound = std::abs(signal.offset) + std::abs(signal.slope) * duration;
  for (const SineTerm& sine : signal.sines) bound += std::abs(sine.amplitude);
  return bound;
}

std::vector<std::string> gain_warnings(const Scenario& s) {
  std::vector<std::string> warnings;
  for (std::size_t i = 0; i < kChannels; ++i) {
    const std::string_view channel = kChannelNames[i];
    const double bound = amplitude_bound(s.disturbance[i], s.simulation.duration);
    if (bound == 0.0) continue;
    const double alpha = s.observer.alpha[i];
    // Finite-time convergence needs alpha > f+ and, at the limit p -> 0,
    // lambda > sqrt(2 / (alpha - f+)) (alpha + f+)  (SPEC §3).
    if (alpha <= bound) {
      warnings.push_back(fmt::format(
          "observer.alpha.{} = {} does not exceed the disturbance bound {:.4g}: the observer "
          "may not converge",
          channel, alpha, bound));
    } else if (const double lambda_min = std::sqrt(2.0 / (alpha - bound)) * (alpha + bound);
               s.observer.lambda[i] <= lambda_min) {
      warnings.push_back(fmt::format(
          "observer.lambda.{} = {} is below sqrt(2/(alpha - f+)) (alpha + f+) = {:.4g} for the "
          "disturbance bound f+ = {:.4g}: the observer may not converge",
          channel, s.observer.lambda[i], lambda_min, bound));
    }
    if (!s.controller.compensation && s.controller.k1[i] <= bound) {
      warnings.push_back(fmt::format(
          "controller.k1.{} = {} does not exceed the disturbance bound {:.4g} and compensation "
          "is off: tracking is not guaranteed",
          channel, s.controller.k1[i], bound));
    }
  }
  return warnings;
}

}  // namespace quadsim
