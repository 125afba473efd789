// What the tuning-file reader must do with any input, checked by the fuzzer
// (fuzz_tune_file.cpp) and, on the saved regression inputs, by the unit tests
// (tests/test_tune.cpp). The input is the text of a tuning file whose folder is
// `base_directory` (configs/, so `base: case3.yaml` resolves).
#pragma once

#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <typeinfo>

#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/tune/tune_file.hpp"
#include "sweep_properties.hpp"

namespace quadsim::fuzz {

/// Parses `input`; returns what went wrong when the reader broke a property:
/// - it may only refuse with a one-line io::ScenarioError;
/// - an accepted file has 1 to 32 parameters with finite low < high (low > 0
///   on a log scale) whose mapping gives the bounds at u = 0 and 1 and stays
///   inside them at u = 0.5; one or two objectives, two only with nsga2 and
///   minimize; a population the algorithm takes; and its resolved YAML reads
///   back as YAML.
inline std::optional<std::string> broken_tune_property(std::string_view input,
                                                       const std::filesystem::path& base_directory) {
  try {
    const tune::TuneSpec spec = tune::parse_tune(input, "fuzz_tune.yaml", base_directory);
    if (spec.parameters.empty() || spec.parameters.size() > tune::kMaxParameters) {
      return "accepted " + std::to_string(spec.parameters.size()) + " parameters";
    }
    for (const tune::Parameter& parameter : spec.parameters) {
      if (!(parameter.low < parameter.high) || !std::isfinite(parameter.low) ||
          !std::isfinite(parameter.high) ||
          (parameter.scale == tune::Scale::log && parameter.low <= 0.0)) {
        return "accepted the bounds of " + parameter.key;
      }
      const double middle = parameter.value(0.5);
      if (parameter.value(0.0) != parameter.low || parameter.value(1.0) != parameter.high ||
          !(middle >= parameter.low && middle <= parameter.high)) {
        return "the unit cube does not map onto the bounds of " + parameter.key;
      }
    }
    const bool front = spec.objectives.size() == 2;
    if (spec.objectives.empty() || spec.objectives.size() > 2 ||
        front != (spec.algorithm.name == "nsga2") ||
        (front && spec.direction == tune::Direction::maximize)) {
      return "accepted " + std::to_string(spec.objectives.size()) + " objectives with " +
             spec.algorithm.name;
    }
    if (spec.algorithm.population < 2 ||
        (front && (spec.algorithm.population < 8 || spec.algorithm.population % 4 != 0))) {
      return "accepted a population of " + std::to_string(spec.algorithm.population);
    }
    (void)tune::resolved_yaml(spec);
  } catch (const io::ScenarioError& error) {
    return broken_by_refusal(error);
  } catch (const std::exception& error) {
    return std::string("threw ") + typeid(error).name() + " instead of ScenarioError: " +
           error.what();
  }
  return std::nullopt;
}

}  // namespace quadsim::fuzz
