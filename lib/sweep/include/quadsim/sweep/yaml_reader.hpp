// Strict reading of the small YAML files that drive many runs (the sweep file,
// the tuning file): a map's keys checked against the allowed ones, numbers and
// counts checked, dotted scenario keys claimed once, and every error an
// io::ScenarioError that names file:line:col and the key path, in one line.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/sweep/sweep_file.hpp"

namespace quadsim::sweep {

/// Such a file is a few hundred bytes; refuse what cannot be one.
inline constexpr std::uintmax_t kMaxDriverFileBytes = std::uintmax_t{1} << 20;
/// Counts (linspace points, samples, seeds) beyond this are mistakes.
inline constexpr std::uint64_t kMaxCount = 10'000'000;

/// One entry of a map: its name, key node and value node.
struct Member {
  std::string name;
  YAML::Node key;
  YAML::Node value;
};

/// `text` as one line of at most `longest` bytes: control bytes as \xNN, since a
/// message is one line (yaml-cpp quotes an offending newline, and a value may
/// span lines; both found by fuzz_sweep_file).
std::string one_line(std::string_view text, std::size_t longest);

/// The most of a key path or file name a message shows.
inline constexpr std::size_t kLongestPath = 200;

/// "a map", "a list", "'value'" (shortened) or "nothing", for messages.
std::string describe_node(const YAML::Node& node);

/// A scalar that is not quoted ('!' is yaml-cpp's tag of a quoted scalar).
bool is_plain_scalar(const YAML::Node& node);

/// A finite double written in full (from_chars; a leading '+' allowed).
std::optional<double> parse_finite(std::string_view text);

/// The root node of `yaml`; a syntax error names source_name:line:col, and an
/// empty document is an error saying `empty_message`.
YAML::Node parse_root(std::string_view yaml, std::string_view source_name,
                      std::string_view empty_message);

/// The text of the file `path` (at most kMaxDriverFileBytes), whose kind
/// `what` ("sweep file") the errors name.
std::string read_driver_file(const std::filesystem::path& path, std::string_view what);

class StrictReader {
 public:
  /// `base_directory` resolves `base:`; `file_kind` names the file in messages
  /// ("sweep file"); `output_reason` says why it may not set output.file ("is
  /// set by the sweep for each run (DIR/runs/...)").
  StrictReader(std::string source_name, std::filesystem::path base_directory,
               std::string file_kind, std::string output_reason);

  [[nodiscard]] const std::string& source_name() const { return source_name_; }

  /// "file:line:col" of `node` (the file alone when the node has no mark).
  [[nodiscard]] std::string at(const YAML::Node& node) const;

  [[noreturn]] void fail(const YAML::Node& node, std::string_view path,
                         std::string_view message) const;

  /// The entries of `map` (null reads as empty) in file order; a repeated key, a
  /// key that is not a name, or one outside `allowed` (when given) is an error.
  [[nodiscard]] std::vector<Member> members(const YAML::Node& map, std::string_view path,
                                            const std::vector<std::string>& allowed) const;

  [[nodiscard]] double number(const YAML::Node& node, std::string_view path) const;

  [[nodiscard]] std::uint64_t count(const YAML::Node& node, std::string_view path,
                                    std::uint64_t minimum,
                                    std::uint64_t maximum = kMaxCount) const;

  /// A dotted scenario key: non-empty segments; not output.file; given once
  /// across the sections that name keys. `section` prefixes the path in errors.
  void claim_key(const Member& member, std::string_view section);
  /// Claims `key` (written at `member`) under another name, such as seeds' `seed`.
  void claim_key_as(const Member& member, const std::string& key, std::string_view path);
  [[nodiscard]] bool claimed(const std::string& key) const { return claimed_.contains(key); }

  /// The `set` section: fixed overrides, one value each.
  std::vector<Axis> fixed_settings(const YAML::Node& map);

  /// `base:` resolved against the file's folder; the file must exist.
  [[nodiscard]] std::filesystem::path base_path(const YAML::Node& node) const;

 private:
  std::string source_name_;
  std::filesystem::path base_directory_;
  std::string file_kind_;
  std::string output_reason_;
  std::map<std::string, std::string> claimed_;  // key -> where it was first given
};

}  // namespace quadsim::sweep
