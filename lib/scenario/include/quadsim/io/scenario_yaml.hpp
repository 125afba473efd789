// Scenario YAML (SPEC §10) to and from quadsim::Scenario. Loading is strict: an
// unknown key, a wrong type or an out-of-range value is a ScenarioError whose
// message names the file, line, column and key path (and the nearest valid key).
// YAML aliases (*name) and more than one document per file are refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/core/scenario.hpp"

namespace quadsim::io {

/// What the loader accepts at most, so that a hostile or mistaken file is refused
/// with a message instead of exhausting memory, stack or time. A real scenario is
/// a few kilobytes, about 200 nodes and 5 levels deep.
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 20;  // 1 MiB
inline constexpr int kMaxNesting = 32;              // maps and lists inside each other
inline constexpr std::size_t kMaxNodes = 10'000;    // maps, lists and scalars
inline constexpr std::size_t kMaxScalarLength = 4096;  // bytes of one key or value
/// `name` names the output file results/<name>.h5 and its temporary sibling,
/// which must fit a file name (255 bytes).
inline constexpr std::size_t kMaxNameLength = 200;
/// N = T / dt at most: 1e12 steps take weeks at ~2 us a step, and a larger count
/// no longer fits the step counter exactly.
inline constexpr double kMaxSteps = 1e12;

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

/// True when YAML reads `text` as the plain scalar of the same text and that
/// text is a number: digits, signs, points and exponents only, read whole by
/// from_chars (not "-", ".", "1e" or "1e999"). Such a value needs no parser (a
/// parse costs ~45 K instructions, and a sweep sets a few values a run).
bool is_plain_number(std::string_view text);

/// Reads, applies the overrides in order, converts and validates.
Scenario load_scenario_file(const std::filesystem::path& path,
                            std::span<const Override> overrides = {});

/// The same from YAML text; `source_name` stands for the file in messages.
Scenario load_scenario_string(std::string_view yaml, std::string_view source_name,
                              std::span<const Override> overrides = {});

/// One scenario text for many runs that each override it (sweeps, tuning): the
/// text is parsed once, and each scenario() starts from a copy of that tree,
/// about five times cheaper than parsing the text again (each thread keeps its
/// copy, and copies again only the top-level entries that the overrides of
/// its last call touched). It returns what
/// load_scenario_string(text, source_name, overrides) returns, and throws its
/// errors word for word (a failing run is read again from the text, whose tree
/// knows lines and columns). Safe to call from several threads.
class ScenarioSource {
 public:
  ScenarioSource(std::string text, std::string source_name);
  ~ScenarioSource();
  ScenarioSource(const ScenarioSource&) = delete;
  ScenarioSource& operator=(const ScenarioSource&) = delete;

  [[nodiscard]] Scenario scenario(std::span<const Override> overrides = {}) const;
  [[nodiscard]] const std::string& text() const { return text_; }
  [[nodiscard]] const std::string& source_name() const { return source_name_; }

 private:
  struct Tree;
  std::string text_;
  std::string source_name_;
  std::uint64_t id_;  // which source a thread's copy of a tree is of (scenario_yaml.cpp)
  std::unique_ptr<Tree> tree_;  // null when the text is refused: scenario() then reports why
};

/// The fully resolved scenario as YAML that load_scenario_string() reads back to
/// an equal Scenario (every key written, numbers with round-trip precision).
std::string to_yaml(const Scenario& scenario);

/// The hint the loader appends to an unknown-key error: " (did you mean 'k1'?)"
/// when a name in `valid` is close to `typed`, else " (expected one of: ...)".
/// For other strict YAML readers (the sweep file) to word their errors alike.
std::string key_suggestion(std::string_view typed, const std::vector<std::string>& valid);

}  // namespace quadsim::io
