#include "quadsim/core/batch.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "batch_kernels.hpp"

namespace quadsim {

namespace {

bool cpu_has(LanePath path) {
#if defined(QUADSIM_LANE_KERNELS_X86)
  switch (path) {
    case LanePath::scalar:
    case LanePath::sse2:
      return true;
    case LanePath::avx2:
      return __builtin_cpu_supports("avx2");
    case LanePath::avx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
#else
  return path == LanePath::scalar || path == LanePath::sse2;
#endif
}

constexpr LanePath kPaths[] = {LanePath::scalar, LanePath::sse2, LanePath::avx2,
                               LanePath::avx512};

std::string_view rotors_of(const Scenario& s) {
  if (!s.rotors()) return "none";
  return s.actuators.time_constant > 0.0 ? "lagged" : "ideal";
}

}  // namespace

std::size_t lanes_of(LanePath path) {
  switch (path) {
    case LanePath::scalar:
      return 1;
    case LanePath::sse2:
      return 2;
    case LanePath::avx2:
      return 4;
    case LanePath::avx512:
      return 8;
  }
  return 1;
}

std::string_view name_of(LanePath path) {
  switch (path) {
    case LanePath::scalar:
      return "scalar";
    case LanePath::sse2:
      return "sse2";
    case LanePath::avx2:
      return "avx2";
    case LanePath::avx512:
      return "avx512";
  }
  return "scalar";
}

std::vector<LanePath> available_lane_paths() {
  std::vector<LanePath> paths;
  for (LanePath path : kPaths) {
    if (cpu_has(path)) paths.push_back(path);
  }
  return paths;
}

LanePath widest_lane_path(std::size_t max_lanes) {
  LanePath widest = LanePath::scalar;
  for (LanePath path : kPaths) {
    if (cpu_has(path) && (max_lanes == 0 || lanes_of(path) <= max_lanes)) widest = path;
  }
  return widest;
}

std::string batch_key(const Scenario& s) {
  bool quantized = false;
  for (double step : s.sensors.quantization) quantized = quantized || step > 0.0;
  // The spectrum components of each signal (SPEC §12.2), which a batch turns in
  // lanes: their count, not their values.
  std::string spectra;
  const auto add_spectra = [&spectra](std::string_view path, const Signal& signal) {
    if (signal.spectra.empty()) return;
    spectra += fmt::format(" {}:", path);
    for (const SpectrumTerm& term : signal.spectra) spectra += fmt::format("{},", term.components);
  };
  for (std::size_t i = 0; i < kChannels; ++i) {
    add_spectra(fmt::format("reference.{}", kChannelNames[i]), s.reference[i]);
    add_spectra(fmt::format("disturbance.{}", kChannelNames[i]), s.disturbance[i]);
  }
  // Attitude mode, the rotors, the observer kind and whether the controller has a
  // model of its own choose the layout (the paper's, the general one, with the
  // command filter, the rotors' lag) and what the loop computes. The sample time
  // (0: continuous control) sets the steps at which the law runs and the Ts of
  // the observer's and the filter's steps (SPEC §13.3), bit for bit.
  return fmt::format("attitude_mode={} rotors={} observer={} mismatch={} sensor={} "
                     "quantized={} switching={} feedback={} sample_time={:a} integrator={} "
                     "dt={:a} steps={} every={} trajectory={} spectra={{{} }}",
                     s.attitude_mode(), rotors_of(s), name_of(kObserverKindNames, s.observer.kind),
                     !s.controller.model.empty(),
                     s.sensors.active(), quantized,
                     name_of(kSwitchingNames, s.controller.switching),
                     name_of(kFeedbackNames, s.controller.feedback), s.controller.sample_time,
                     name_of(kIntegratorNames, s.simulation.integrator), s.simulation.dt,
                     s.steps(), s.output.every, s.output.trajectory, spectra);
}

std::vector<RunResult> simulate_batch(std::span<const Scenario> scenarios,
                                      const RunOptions& options,
                                      std::span<Recorder* const> recorders, LanePath path) {
  if (scenarios.empty() || scenarios.size() > lanes_of(path)) {
    throw std::invalid_argument(fmt::format("a batch on {} holds 1 to {} scenarios, not {}",
                                            name_of(path), lanes_of(path), scenarios.size()));
  }
  if (!recorders.empty() && recorders.size() != scenarios.size()) {
    throw std::invalid_argument("a batch needs one recorder per scenario, or none");
  }
  const std::string key = batch_key(scenarios.front());
  for (const Scenario& scenario : scenarios) {
    if (batch_key(scenario) != key) {
      throw std::invalid_argument("a batch's scenarios must share one batch_key");
    }
  }
  if (!cpu_has(path)) {
    throw std::invalid_argument(fmt::format("this CPU does not run {}", name_of(path)));
  }
  std::vector<RunResult> results(scenarios.size());
  batch_kernels::Kernel kernel = nullptr;
  switch (path) {
    case LanePath::scalar:  // the single run, one lane at a time
      for (std::size_t k = 0; k < scenarios.size(); ++k) {
        results[k] = simulate(scenarios[k], options, recorders.empty() ? nullptr : recorders[k]);
      }
      return results;
    case LanePath::sse2:
      kernel = batch_kernels::run_lanes_2;
      break;
#if defined(QUADSIM_LANE_KERNELS_X86)
    case LanePath::avx2:
      kernel = batch_kernels::run_lanes_4;
      break;
    case LanePath::avx512:
      kernel = batch_kernels::run_lanes_8;
      break;
#else
    default:
      break;
#endif
  }
  kernel(scenarios.data(), scenarios.size(), options, recorders.empty() ? nullptr : recorders.data(),
         results.data());
  return results;
}

}  // namespace quadsim
