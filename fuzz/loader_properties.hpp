// What the scenario loader must do with any input, checked by the fuzzer
// (fuzz_scenario_yaml.cpp) and, on the saved regression inputs, by the unit tests
// (tests/test_bad_configs.cpp).
//
// An input is YAML text; its lines "#set KEY=VALUE" are also applied as `--set`
// overrides (they are comments, so the document itself is unchanged).
#pragma once

#include <algorithm>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::fuzz {

/// An error line longer than this is not a clear message: some input reached it
/// without an excerpt.
inline constexpr std::size_t kMaxMessageLength = 1000;

inline std::vector<io::Override> overrides_in(std::string_view input) {
  constexpr std::string_view kMarker = "#set ";
  std::vector<io::Override> overrides;
  std::size_t start = 0;
  while (start < input.size()) {
    const std::size_t end = std::min(input.find('\n', start), input.size());
    const std::string_view line = input.substr(start, end - start);
    if (line.starts_with(kMarker)) {
      try {
        overrides.push_back(io::parse_override(line.substr(kMarker.size())));
      } catch (const io::ScenarioError&) {
        // A malformed override is the CLI's usage error, not the loader's input.
      }
    }
    start = end + 1;
  }
  return overrides;
}

/// Loads `input`; returns what went wrong when the loader broke a property:
/// - it may only refuse with ScenarioError, whose message is one short line;
/// - a scenario it accepts has a step count in (0, kMaxSteps], and its resolved
///   YAML (to_yaml) loads again to the same resolved YAML.
inline std::optional<std::string> broken_loader_property(std::string_view input) {
  const std::vector<io::Override> overrides = overrides_in(input);
  Scenario scenario;
  try {
    scenario = io::load_scenario_string(input, "fuzz.yaml", overrides);
  } catch (const io::ScenarioError& error) {
    const std::string_view message = error.what();
    if (message.find('\n') != std::string_view::npos) {
      return "the error is more than one line: " + std::string(message);
    }
    if (message.size() > kMaxMessageLength) {
      return "the error is " + std::to_string(message.size()) + " bytes long";
    }
    return std::nullopt;
  } catch (const std::exception& error) {
    return std::string("load threw ") + typeid(error).name() + " instead of ScenarioError: " +
           error.what();
  }
  if (scenario.steps() < 1 || static_cast<double>(scenario.steps()) > io::kMaxSteps) {
    return "accepted a scenario of " + std::to_string(scenario.steps()) + " steps";
  }
  const std::string resolved = io::to_yaml(scenario);
  try {
    const std::string again = io::to_yaml(io::load_scenario_string(resolved, "resolved.yaml"));
    if (again != resolved) {
      return "the resolved YAML changed on reload:\n" + resolved + "\n" + again;
    }
  } catch (const std::exception& error) {
    return "the resolved YAML does not load again: " + std::string(error.what()) + "\n" + resolved;
  }
  return std::nullopt;
}

}  // namespace quadsim::fuzz
