// Scenario YAML (SPEC §10) to and from quadsim::Scenario. Loading is strict: an
// unknown key, a wrong type or an out-of-range value is a ScenarioError whose
// message names the file, line, column and key path (and the nearest valid key).
#pragma once

#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/core/scenario.hpp"

namespace quadsim::io {

/// A fully formatted, user-facing configuration error, e.g.
///   configs/case3.yaml:12:5: controller.k11: unknown key (did you mean 'k1'?)
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One `--set KEY=VALUE` override: a dotted key path (integer segments index
/// lists) and a value parsed as YAML.
struct Override {
  std::string key;
  std::string value;
};

/// Splits "KEY=VALUE"; throws ScenarioError when there is no '=' or no key.
Override parse_override(std::string_view text);

/// Reads, applies the overrides in order, converts and validates.
Scenario load_scenario_file(const std::filesystem::path& path,
                            std::span<const Override> overrides = {});

/// The same from YAML text; `source_name` stands for the file in messages.
Scenario load_scenario_string(std::string_view yaml, std::string_view source_name,
                              std::span<const Override> overrides = {});

/// The fully resolved scenario as YAML that load_scenario_string() reads back to
/// an equal Scenario (every key written, numbers with round-trip precision).
std::string to_yaml(const Scenario& scenario);

}  // namespace quadsim::io
