// Scenario YAML (SPEC §10) -> quadsim::Scenario, strictly.
//
// The schema is written once (scenario_schema.hpp): Reader here walks a YAML tree
// through it into a Scenario, Writer (scenario_writer.cpp) walks a Scenario
// through it into YAML text, and the keys each map declares there are the only
// valid keys (unknown-key errors and their suggestions come from the same
// calls). The text is parsed, bounded, by yaml_document.cpp. Range rules live in
// quadsim::validate(); this file maps its key paths back to YAML locations, and
// applies --set overrides (SPEC §10) to the tree before it is read.
#include "quadsim/io/scenario_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <system_error>
#include <type_traits>
#include <utility>

#include "scenario_schema.hpp"
#include "yaml_document.hpp"

namespace quadsim::io {
namespace {

using detail::describe_scenario;
using detail::describe_signal;
using detail::parse_screened;
using detail::Presence;
using detail::YamlRejection;

// ---------------------------------------------------------------------------
// Key paths, locations and suggestions.

// Appended rather than formatted: a scenario's load joins ~340 paths and
// locates ~120 nodes, ~0.25 M instructions through fmt::format.
std::string join_path(std::string_view parent, std::string_view segment) {
  std::string path;
  path.reserve(parent.size() + 1 + segment.size());
  if (!parent.empty()) path.append(parent).push_back('.');
  return path.append(segment);
}

/// True when `prefix` is `path` or one of its leading dotted segments.
bool is_path_prefix(std::string_view prefix, std::string_view path) {
  return path.starts_with(prefix) && (path.size() == prefix.size() || path[prefix.size()] == '.');
}

/// Where a node sits. `yaml` is the path as the document spells it (list items by
/// position), which is what `--set` keys name; `canonical` is the path validate()
/// uses and messages show (per-channel list items by channel name).
struct KeyPath {
  std::string yaml;
  std::string canonical;

  [[nodiscard]] KeyPath child(std::string_view segment) const { return child(segment, segment); }
  [[nodiscard]] KeyPath child(std::string_view yaml_segment,
                              std::string_view canonical_segment) const {
    return {join_path(yaml, yaml_segment), join_path(canonical, canonical_segment)};
  }
};

/// User text as a message shows it: whole when short, else its start and length,
/// so that a 4 KiB value does not become a 4 KiB error line.
std::string excerpt(std::string_view text) {
  constexpr std::size_t kShown = 40;
  if (text.size() <= kShown) return std::string(text);
  return fmt::format("{}... ({} bytes)", text.substr(0, kShown), text.size());
}

std::string override_text(const Override& override_arg) {
  return fmt::format("--set {}={}", excerpt(override_arg.key), excerpt(override_arg.value));
}

/// Turns a node's path and mark into the location that starts a message: the
/// `--set` that wrote the node, else file:line:col (1-based), else the file.
class Locator {
 public:
  Locator(std::string source_name, std::span<const Override> overrides)
      : source_name_(std::move(source_name)), overrides_(overrides) {}

  [[nodiscard]] std::string locate(std::string_view yaml_path, const YAML::Mark& mark) const {
    // A later override wins over an earlier one at the same place.
    for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
      if (is_path_prefix(it->key, yaml_path)) return override_text(*it);
    }
    if (!mark.is_null()) return at_mark(mark);
    // No mark: an intermediate map that an override created on its way down.
    for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
      if (is_path_prefix(yaml_path, it->key)) return override_text(*it);
    }
    return source_name_;
  }

  [[nodiscard]] std::string at_mark(const YAML::Mark& mark) const {
    return source_name_ + ':' + std::to_string(mark.line + 1) + ':' +
           std::to_string(mark.column + 1);
  }
  [[nodiscard]] const std::string& source_name() const { return source_name_; }

 private:
  std::string source_name_;
  std::span<const Override> overrides_;
};

/// Every message is one line: control characters that came from the input (a
/// quoted key or value, a file name) are shown escaped.
[[noreturn]] void throw_one_line(std::string_view message) {
  std::string line;
  for (const char c : message) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      line += "\\n";
    } else if (c == '\t') {
      line += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      line += fmt::format("\\x{:02x}", byte);
    } else {
      line += c;
    }
  }
  throw ScenarioError(line);
}

[[noreturn]] void fail(std::string_view location, std::string_view path, std::string_view message) {
  if (path.empty()) throw_one_line(fmt::format("{}: {}", location, message));
  throw_one_line(fmt::format("{}: {}: {}", location, path, message));
}

/// Levenshtein distance counting a swap of adjacent characters as one edit
/// (optimal string alignment), so "omgea" is one edit from "omega".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

/// " (did you mean 'k1'?)" when a valid name is close to `typed` (at most one
/// edit per three characters), else " (expected one of: a, b, c)".
std::string suggestion(std::string_view typed, const std::vector<std::string>& valid) {
  const std::size_t tolerance = std::max<std::size_t>(1, typed.size() / 3);
  std::optional<std::string_view> nearest;
  std::size_t nearest_distance = tolerance + 1;
  for (const std::string& name : valid) {
    const std::size_t distance = edit_distance(typed, name);
    if (distance < nearest_distance) {
      nearest = name;
      nearest_distance = distance;
    }
  }
  if (nearest) return fmt::format(" (did you mean '{}'?)", *nearest);
  return fmt::format(" (expected one of: {})", fmt::join(valid, ", "));
}

std::string describe_node(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? fmt::format("the quoted string \"{}\"", excerpt(node.Scalar()))
                               : fmt::format("'{}'", excerpt(node.Scalar()));
    default: return "nothing";
  }
}

// ---------------------------------------------------------------------------
// Scalars. Numbers are parsed with from_chars (exact, locale-free); quoted
// scalars are strings, never numbers or booleans.

bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

/// The YAML spellings of infinity and NaN (.inf, -.Inf, .NaN, ...), refused by name.
bool names_non_finite(std::string_view text) {
  std::string lowered;
  for (char c : text) lowered += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string_view rest = lowered;
  if (rest.starts_with('+') || rest.starts_with('-')) rest.remove_prefix(1);
  if (rest.starts_with('.')) rest.remove_prefix(1);
  return rest == "inf" || rest == "infinity" || rest == "nan";
}

/// Well-formed UTF-8 (RFC 3629): no overlong forms, surrogates or code points
/// beyond U+10FFFF.
bool is_utf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    unsigned min_second = 0x80, max_second = 0xbf;  // the second byte's range
    if (lead < 0x80) {
      length = 1;
    } else if (lead >= 0xc2 && lead <= 0xdf) {
      length = 2;
    } else if (lead >= 0xe0 && lead <= 0xef) {
      length = 3;
      if (lead == 0xe0) min_second = 0xa0;  // overlong
      if (lead == 0xed) max_second = 0x9f;  // surrogates
    } else if (lead >= 0xf0 && lead <= 0xf4) {
      length = 4;
      if (lead == 0xf0) min_second = 0x90;  // overlong
      if (lead == 0xf4) max_second = 0x8f;  // beyond U+10FFFF
    } else {
      return false;
    }
    if (i + length > text.size()) return false;
    for (std::size_t k = 1; k < length; ++k) {
      const auto byte = static_cast<unsigned char>(text[i + k]);
      const unsigned low = k == 1 ? min_second : 0x80, high = k == 1 ? max_second : 0xbf;
      if (byte < low || byte > high) return false;
    }
    i += length;
  }
  return true;
}

template <class Number>
struct ParsedNumber {
  Number value{};
  std::errc error = std::errc{};  // invalid_argument or result_out_of_range
};

template <class Number>
ParsedNumber<Number> parse_number_text(std::string_view text) {
  if (text.starts_with('+')) text.remove_prefix(1);
  ParsedNumber<Number> parsed;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed.value);
  parsed.error = end == text.data() + text.size() ? error : std::errc::invalid_argument;
  return parsed;
}

/// A list index in a --set key: digits without a leading zero.
std::optional<std::size_t> parse_index(std::string_view segment) {
  if (segment.empty() || (segment.size() > 1 && segment[0] == '0')) return std::nullopt;
  if (!std::all_of(segment.begin(), segment.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  const ParsedNumber<std::size_t> index = parse_number_text<std::size_t>(segment);
  if (index.error != std::errc{}) return std::nullopt;
  return index.value;
}

/// Canonical path -> location of the node it was read from, so that validate()'s
/// ConfigError paths point back into the file or at a --set. Only kept when a
/// message needs it: a scenario is read without it (its ~300 locations took a
/// fifth of a resolution's instructions) and read again with it after a failure.
/// Whether it is kept is asked here only: the reader hands over how to locate,
/// and only a kept index calls that.
class LocationIndex {
 public:
  explicit LocationIndex(bool kept) : kept_(kept) {}

  /// Keeps locate()'s location under canonical_path(): both are made only
  /// when the index is kept.
  template <class CanonicalPath, class Locate>
  void record(CanonicalPath&& canonical_path, Locate&& locate) {
    if (kept_) locations_[canonical_path()] = locate();
  }

  /// Keeps locate()'s location under each channel of `canonical_path` (a
  /// per-channel value given once for all six).
  template <class Locate>
  void record_channels(const std::string& canonical_path, Locate&& locate) {
    if (!kept_) return;
    const std::string location = locate();
    for (std::string_view channel : kChannelNames) {
      locations_[join_path(canonical_path, channel)] = location;
    }
  }

  /// Registers every location under `from` again under `to` (a disturbance
  /// channel that takes the `all` signal points at `all`).
  void alias(const std::string& from, const std::string& to) {
    if (!kept_) return;
    std::vector<std::pair<std::string, std::string>> copies;
    for (const auto& [path, location] : locations_) {
      if (is_path_prefix(from, path)) copies.emplace_back(to + path.substr(from.size()), location);
    }
    for (auto& [path, location] : copies) locations_[path] = std::move(location);
  }

  /// The location of the longest registered prefix of `path`.
  [[nodiscard]] std::optional<std::string> find(std::string_view path) const {
    while (!path.empty()) {
      if (const auto it = locations_.find(std::string(path)); it != locations_.end()) {
        return it->second;
      }
      const std::size_t dot = path.rfind('.');
      path = dot == std::string_view::npos ? std::string_view{} : path.substr(0, dot);
    }
    return std::nullopt;
  }

 private:
  bool kept_;
  std::map<std::string, std::string> locations_;
};

// ---------------------------------------------------------------------------
// Reader: YAML tree -> Scenario, strictly.

class Reader {
 public:
  Reader(const Locator& locator, LocationIndex& locations)
      : locator_(locator), locations_(locations) {}

  /// Reads the top-level map through `describe`.
  template <class Describe>
  void read_document(const YAML::Node& root, Describe&& describe) {
    within_map(root, KeyPath{}, describe);
  }

  template <class Value>
  void scalar(std::string_view key, Value& value, Presence presence = Presence::optional) {
    if (const Member* member = find_member(key, presence)) {
      value = read<Value>(member->value, ChildPath{current_path(), key, key});
    }
  }

  template <class Enum, std::size_t N>
  void choice(std::string_view key, Enum& value, const std::array<EnumName<Enum>, N>& names,
              Presence presence = Presence::optional) {
    const Member* member = find_member(key, presence);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    const std::string text = read<std::string>(member->value, path);
    const std::optional<Enum> parsed = parse_enum(names, text);
    if (!parsed) {
      std::vector<std::string_view> choices;
      for (const auto& entry : names) choices.push_back(entry.name);
      fail_at(path, member->value,
              fmt::format("'{}' is not a valid choice (expected one of: {})", excerpt(text),
                          fmt::join(choices, ", ")));
    }
    value = *parsed;
  }

  template <std::size_t N>
  void fixed_list(std::string_view key, std::array<double, N>& values,
                  Presence presence = Presence::optional) {
    const Member* member = find_member(key, presence);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    const YAML::Node& node = member->value;
    if (!node.IsSequence() || node.size() != N) {
      fail_at(path, node, fmt::format("expected a list of {} numbers, got {}", N,
                                      node.IsSequence() ? fmt::format("{} items", node.size())
                                                        : describe_node(node)));
    }
    record(path, node);
    for (std::size_t i = 0; i < N; ++i) {
      const std::string index = std::to_string(i);
      values[i] = read<double>(node[i], ChildPath{path, index, index});
    }
  }

  /// A value that stays absent unless given (controller.model, SPEC §13.4).
  void optional_scalar(std::string_view key, std::optional<double>& value) {
    if (const Member* member = find_member(key, Presence::optional)) {
      value = read<double>(member->value, ChildPath{current_path(), key, key});
    }
  }

  template <std::size_t N>
  void optional_fixed_list(std::string_view key, std::optional<std::array<double, N>>& values) {
    if (!find_member(key, Presence::optional)) return;
    fixed_list(key, values.emplace());
  }

  /// Per-channel value (SPEC §10): a scalar for all six, a list of six, or a map
  /// of channel names with an optional `default`; channels the map leaves out keep
  /// `default`, or the value already in `values` (the key's own default).
  void per_channel(std::string_view key, PerChannel& values) {
    const Member* member = find_member(key, Presence::optional);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    const YAML::Node& node = member->value;
    record(path, node);
    if (is_plain_scalar(node)) {
      values = filled(read<double>(node, path));
      locations_.record_channels(path.canonical, [&] { return locate(path, node); });
    } else if (node.IsSequence()) {
      if (node.size() != kChannels) {
        fail_at(path, node, fmt::format("expected 6 values (phi, theta, psi, x, y, z), got {}",
                                        node.size()));
      }
      for (std::size_t i = 0; i < kChannels; ++i) {
        const std::string index = std::to_string(i);
        values[i] = read<double>(node[i], ChildPath{path, index, kChannelNames[i]});
      }
    } else if (node.IsMap()) {
      within_map(node, path, [&] {
        const Member* fallback = find_member("default", Presence::optional);
        const double fallback_value =
            fallback ? read<double>(fallback->value, ChildPath{path, "default", "default"}) : 0.0;
        for (std::size_t i = 0; i < kChannels; ++i) {
          const std::string_view channel = kChannelNames[i];
          if (const Member* given = find_member(channel, Presence::optional)) {
            values[i] = read<double>(given->value, ChildPath{path, channel, channel});
          } else if (fallback) {
            values[i] = fallback_value;
            locations_.record([&] { return path.child(channel).canonical; },
                              [&] { return locate(path.child("default"), fallback->value); });
          }
        }
      });
    } else {
      fail_wrong_type(path, node, "a number, a list of 6 or a map of channel names");
    }
  }

  template <class Describe>
  void section(std::string_view key, Describe&& describe) {
    const Member* member = find_member(key, Presence::optional);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    if (!member->value.IsMap() && !member->value.IsNull()) {
      fail_wrong_type(path, member->value, "a map");
    }
    within_map(member->value, path, describe);
  }

  template <class Describe>
  void optional_section(std::string_view key, Describe&& describe) {
    section(key, describe);
  }

  void signal(std::string_view key, Signal& target) {
    section(key, [&] { describe_signal(*this, target); });
  }

  /// A map from channel name to signal; `all_key`, when given, names a signal
  /// for every channel the map does not name (SPEC §10 `disturbance.all`).
  void signals_by_channel(std::string_view key, std::array<Signal, kChannels>& signals,
                          std::optional<std::string_view> all_key) {
    section(key, [&] {
      const KeyPath& path = current_path();  // the deque keeps it in place
      std::optional<Signal> for_all;
      const Member* all_member = all_key ? find_member(*all_key, Presence::optional) : nullptr;
      if (all_member) signal(*all_key, for_all.emplace());
      bool all_used = false;
      for (std::size_t i = 0; i < kChannels; ++i) {
        const std::string_view channel = kChannelNames[i];
        if (find_member(channel, Presence::optional)) {
          signal(channel, signals[i]);
        } else if (for_all) {
          signals[i] = *for_all;
          locations_.alias(path.child(*all_key).canonical, path.child(channel).canonical);
          all_used = true;
        }
      }
      // An `all` that every channel overrides would be ignored without a word
      // (a sweep over it would change nothing).
      if (all_member && !all_used) {
        fail_at(path.child(*all_key), all_member->key,
                "applies to no channel: every channel is given by name; remove it or a channel");
      }
    });
  }

  template <class Item, class Describe>
  void list(std::string_view key, std::vector<Item>& items, Describe&& describe_item) {
    const Member* member = find_member(key, Presence::optional);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    const YAML::Node& node = member->value;
    if (!node.IsSequence() && !node.IsNull()) {
      fail_wrong_type(path, node, "a list");
    }
    record(path, node);
    items.clear();
    for (std::size_t i = 0; i < node.size(); ++i) {
      const KeyPath item_path = path.child(std::to_string(i));
      const YAML::Node item_node = node[i];
      if (!item_node.IsMap()) {
        fail_wrong_type(item_path, item_node, "a map");
      }
      Item& item = items.emplace_back();
      within_map(item_node, item_path, [&] { describe_item(item); });
    }
  }

  template <class Item, class Describe>
  void list_if_any(std::string_view key, std::vector<Item>& items, Describe&& describe_item) {
    list(key, items, describe_item);
  }

  /// `[[w, S], ...]`: a list of pairs of numbers (a spectrum table, SPEC §12.2).
  void point_list(std::string_view key, std::vector<std::array<double, 2>>& points,
                  Presence presence) {
    const Member* member = find_member(key, presence);
    if (!member) return;
    const KeyPath path = current_path().child(key);
    const YAML::Node& node = member->value;
    if (!node.IsSequence()) fail_wrong_type(path, node, "a list of [w, S] pairs");
    record(path, node);
    points.clear();
    for (std::size_t i = 0; i < node.size(); ++i) {
      const KeyPath item_path = path.child(std::to_string(i));
      const YAML::Node item = node[i];
      if (!item.IsSequence() || item.size() != 2) {
        fail_wrong_type(item_path, item, "a pair [w, S]");
      }
      record(item_path, item);
      points.push_back({read<double>(item[0], ChildPath{item_path, "0", "0"}),
                        read<double>(item[1], ChildPath{item_path, "1", "1"})});
    }
  }

  /// Exactly one of two numbers, e.g. a flat spectrum's `level` or `rms`;
  /// `second_given` tells which.
  void exactly_one_of(std::string_view first_key, double& first, std::string_view second_key,
                      double& second, bool& second_given) {
    const Member* first_member = find_member(first_key, Presence::optional);
    const Member* second_member = find_member(second_key, Presence::optional);
    const KeyPath& path = current_path();  // the deque keeps it in place
    if (first_member && second_member) {
      fail_at(path.child(second_key), second_member->key,
              fmt::format("give either {} or {}, not both", first_key, second_key));
    }
    second_given = second_member != nullptr;
    if (first_member) {
      first = read<double>(first_member->value, ChildPath{path, first_key, first_key});
    } else if (second_member) {
      second = read<double>(second_member->value, ChildPath{path, second_key, second_key});
    } else {
      report_missing(path.child(first_key),
                     fmt::format("required: give {} or {}", first_key, second_key));
    }
  }

  /// The keys that depend on a choice (a spectrum's `shape`): `describe` declares
  /// the ones the chosen value `chosen` uses; any other of `dependent_keys` in the
  /// map is refused by name. Without the choice key (its own error follows) the
  /// dependent keys are only declared.
  template <std::size_t N, class Describe>
  void keys_of_choice(std::string_view choice_key, std::string_view chosen,
                      const std::array<std::string_view, N>& dependent_keys,
                      Describe&& describe) {
    MapScope& scope = scopes_.back();
    const auto given = [&](std::string_view key) {
      return std::any_of(scope.members.begin(), scope.members.end(),
                         [&](const Member& member) { return member.name == key; });
    };
    if (!given(choice_key)) {
      for (std::string_view key : dependent_keys) find_member(key, Presence::optional);
      return;
    }
    const std::size_t declared_before = scope.declared.size();
    describe();
    const std::vector<std::string> used(scope.declared.begin() +
                                            static_cast<std::ptrdiff_t>(declared_before),
                                        scope.declared.end());
    for (const Member& member : scope.members) {
      const bool dependent = std::find(dependent_keys.begin(), dependent_keys.end(),
                                       member.name) != dependent_keys.end();
      if (dependent && std::find(used.begin(), used.end(), member.name) == used.end()) {
        fail_at(scope.path.child(member.name), member.key,
                fmt::format("{} '{}' does not use this key (it takes {})", choice_key, chosen,
                            fmt::join(used, ", ")));
      }
    }
  }

  /// Exactly one of `omega_key` [rad/s] or `frequency_key` [Hz], the latter
  /// converted once here: omega = 2 pi f (SPEC §4).
  void angular_frequency(std::string_view omega_key, std::string_view frequency_key,
                         double& omega) {
    const Member* in_rad_per_s = find_member(omega_key, Presence::optional);
    const Member* in_hz = find_member(frequency_key, Presence::optional);
    const KeyPath& path = current_path();  // the deque keeps it in place
    if (in_rad_per_s && in_hz) {
      fail_at(path.child(frequency_key), in_hz->key,
              fmt::format("give either {} [rad/s] or {} [Hz], not both", omega_key, frequency_key));
    }
    if (!in_rad_per_s && !in_hz) {
      report_missing(path, fmt::format("a sine needs {} [rad/s] or {} [Hz]", omega_key,
                                       frequency_key));
    } else if (in_rad_per_s) {
      omega = read<double>(in_rad_per_s->value, ChildPath{path, omega_key, omega_key});
    } else {
      const KeyPath hz_path = path.child(frequency_key);
      omega = 2.0 * std::numbers::pi * read<double>(in_hz->value, hz_path);
      locations_.record([&] { return path.child(omega_key).canonical; },
                        [&] { return locate(hz_path, in_hz->value); });
    }
  }

 private:
  struct Member {
    std::string name;
    YAML::Node key;
    YAML::Node value;
  };
  struct MapScope {
    KeyPath path;
    YAML::Node map;
    std::vector<Member> members;        // in document order
    std::vector<std::string> declared;  // keys the schema asked for
    // A missing key is reported after the unknown keys: a misspelt key is the
    // likelier cause, and its message names the fix.
    std::optional<std::string> missing_key_error;
  };

  [[nodiscard]] const KeyPath& current_path() const { return scopes_.back().path; }

  /// A value's path, joined only when a message or a kept location needs it
  /// (read() takes it or a KeyPath): joining the path of every value read was
  /// 43 K instructions a resolution of case 3.
  struct ChildPath {
    const KeyPath& parent;
    std::string_view yaml;
    std::string_view canonical;
  };
  static const KeyPath& full(const KeyPath& path) { return path; }
  static KeyPath full(const ChildPath& path) {
    return path.parent.child(path.yaml, path.canonical);
  }

  /// Records that `path` was read from `node` (LocationIndex: when the index is kept).
  void record(const KeyPath& path, const YAML::Node& node) {
    locations_.record([&] { return path.canonical; }, [&] { return locate(path, node); });
  }

  [[nodiscard]] std::string locate(const KeyPath& path, const YAML::Node& node) const {
    return locator_.locate(path.yaml, node.Mark());
  }

  [[noreturn]] void fail_at(const KeyPath& path, const YAML::Node& node,
                            std::string_view message) const {
    fail(locate(path, node), path.canonical, message);
  }

  [[noreturn]] void fail_wrong_type(const KeyPath& path, const YAML::Node& node,
                                    std::string_view expected) const {
    fail_at(path, node, fmt::format("expected {}, got {}", expected, describe_node(node)));
  }

  /// Declares `key` valid in the current map and returns its entry, if present.
  const Member* find_member(std::string_view key, Presence presence) {
    MapScope& scope = scopes_.back();
    if (std::find(scope.declared.begin(), scope.declared.end(), key) == scope.declared.end()) {
      scope.declared.emplace_back(key);
    }
    for (const Member& member : scope.members) {
      if (member.name == key) return &member;
    }
    if (presence == Presence::required) {
      report_missing(scope.path.child(key), "required key is missing");
    }
    return nullptr;
  }

  void report_missing(const KeyPath& path, std::string_view message) {
    MapScope& scope = scopes_.back();
    if (!scope.missing_key_error) {
      scope.missing_key_error =
          fmt::format("{}: {}: {}", locate(scope.path, scope.map), path.canonical, message);
    }
  }

  /// Opens `map` (null reads as an empty map), runs `describe` on it, then
  /// refuses every key that `describe` did not declare.
  template <class Describe>
  void within_map(const YAML::Node& map, const KeyPath& path, Describe&& describe) {
    record(path, map);
    MapScope& scope = scopes_.emplace_back(MapScope{path, map, {}, {}, {}});
    if (map.IsMap()) {
      // A key's path is made only for its message (one for every key of every
      // map: 67 K instructions a resolution of case 3).
      for (const auto& entry : map) {
        if (!entry.first.IsScalar()) {
          fail_wrong_type(path.child("?"), entry.first, "a key name");
        }
        // yaml-cpp keeps both entries of a repeated key; refuse the second one.
        for (const Member& earlier : scope.members) {
          if (earlier.name == entry.first.Scalar()) {
            fail_at(path.child(excerpt(entry.first.Scalar())), entry.first,
                    fmt::format("duplicate key (first given at line {})",
                                earlier.key.Mark().line + 1));
          }
        }
        scope.members.push_back({entry.first.Scalar(), entry.first, entry.second});
      }
    }
    describe();
    const MapScope& done = scopes_.back();
    for (const Member& member : done.members) {
      if (std::find(done.declared.begin(), done.declared.end(), member.name) ==
          done.declared.end()) {
        fail_at(done.path.child(excerpt(member.name)), member.key,
                "unknown key" + suggestion(member.name, done.declared));
      }
    }
    if (done.missing_key_error) throw_one_line(*done.missing_key_error);
    scopes_.pop_back();
  }

  template <class Value, class Path>
  Value read(const YAML::Node& node, const Path& where) {
    locations_.record([&] { return full(where).canonical; },
                      [&] { return locate(full(where), node); });
    if constexpr (std::is_same_v<Value, std::string>) {
      if (node.IsNull()) return {};
      if (!node.IsScalar()) fail_wrong_type(full(where), node, "a string");
      // Text that is not UTF-8 would not survive the resolved YAML (to_yaml).
      if (!is_utf8(node.Scalar())) fail_at(full(where), node, "the text is not valid UTF-8");
      return node.Scalar();
    } else if constexpr (std::is_same_v<Value, bool>) {
      // YAML 1.2 core schema booleans only: not yes/no/on/off.
      const std::string text = is_plain_scalar(node) ? node.Scalar() : std::string();
      if (text == "true" || text == "True" || text == "TRUE") return true;
      if (text == "false" || text == "False" || text == "FALSE") return false;
      fail_wrong_type(full(where), node, "true or false");
    } else {
      constexpr std::string_view kKind = std::is_integral_v<Value> ? "an integer" : "a number";
      if (!is_plain_scalar(node)) fail_wrong_type(full(where), node, kKind);
      const std::string& text = node.Scalar();
      if (names_non_finite(text)) {
        fail_at(full(where), node, fmt::format("must be a finite number, got '{}'", excerpt(text)));
      }
      const ParsedNumber<Value> parsed = parse_number_text<Value>(text);
      if (parsed.error == std::errc::result_out_of_range) {
        fail_at(full(where), node, fmt::format("'{}' is out of range", excerpt(text)));
      }
      if (parsed.error != std::errc{}) {
        fail_at(full(where), node, fmt::format("expected {}, got '{}'", kKind, excerpt(text)));
      }
      return parsed.value;
    }
  }

  const Locator& locator_;
  LocationIndex& locations_;
  std::deque<MapScope> scopes_;  // a deque: Member pointers stay valid as scopes open
};

// ---------------------------------------------------------------------------
// Overrides (SPEC §10 `--set`), applied to the YAML tree before conversion.

std::vector<std::string> split_key(const Override& override_arg) {
  std::vector<std::string> segments;
  std::string_view rest = override_arg.key;
  while (true) {
    const std::size_t dot = rest.find('.');
    segments.emplace_back(rest.substr(0, dot));
    if (segments.back().empty()) {
      fail(override_text(override_arg), excerpt(override_arg.key), "empty segment in the key path");
    }
    if (dot == std::string_view::npos) return segments;
    // Each segment is a level of the tree (and of set_below's recursion).
    if (segments.size() == static_cast<std::size_t>(kMaxNesting)) {
      fail(override_text(override_arg), "",
           fmt::format("the key path is deeper than {} levels", kMaxNesting));
    }
    rest.remove_prefix(dot + 1);
  }
}

/// Sets `value` at segments[depth..] below `node`, creating missing maps; an
/// integer segment indexes an existing list.
void set_below(YAML::Node node, const std::vector<std::string>& segments, std::size_t depth,
               const YAML::Node& value, const Override& override_arg) {
  const std::string& segment = segments[depth];
  const bool last = depth + 1 == segments.size();
  const auto parent_end = segments.begin() + static_cast<std::ptrdiff_t>(depth);
  const std::string parent_path = fmt::format("{}", fmt::join(segments.begin(), parent_end, "."));
  const auto refuse = [&](std::string_view message) {
    fail(override_text(override_arg), excerpt(parent_path), message);
  };

  if (node.IsSequence()) {
    const std::optional<std::size_t> index = parse_index(segment);
    if (!index) refuse(fmt::format("is a list; '{}' is not a list index", excerpt(segment)));
    if (*index >= node.size()) {
      refuse(fmt::format("index {} is out of range (the list has {} items)", *index, node.size()));
    }
    if (last) {
      node[*index] = value;
    } else {
      set_below(node[*index], segments, depth + 1, value, override_arg);
    }
    return;
  }
  if (!node.IsMap() && !node.IsNull()) {
    refuse(fmt::format("is a single value; cannot set '{}' inside it", excerpt(segment)));
  }
  if (last) {
    node[segment] = value;
    return;
  }
  const YAML::Node child = node[segment];
  if (!child.IsDefined() || child.IsNull()) {
    if (parse_index(segments[depth + 1])) {
      fail(override_text(override_arg), excerpt(join_path(parent_path, segment)),
           fmt::format("there is no list to index with '{}'", segments[depth + 1]));
    }
    node[segment] = YAML::Node(YAML::NodeType::Map);
  }
  set_below(node[segment], segments, depth + 1, value, override_arg);
}

void apply_override(YAML::Node& root, const Override& override_arg) {
  YAML::Node value;
  try {
    value = is_plain_number(override_arg.value) ? YAML::Node(override_arg.value)
                                                : parse_screened(override_arg.value);
  } catch (const YamlRejection& rejection) {
    fail(override_text(override_arg), excerpt(override_arg.key),
         rejection.syntax_error ? fmt::format("the value is not valid YAML: {}", rejection.message)
                                : rejection.message);
  }
  set_below(root, split_key(override_arg), 0, value, override_arg);
}

// ---------------------------------------------------------------------------

std::string too_large() {
  return fmt::format("the file is larger than the {} MiB accepted; a scenario is a few kilobytes",
                     kMaxScenarioBytes >> 20);
}

Scenario read_root(YAML::Node root, const Locator& locator, std::span<const Override> overrides);

Scenario load(std::string_view yaml, std::string source_name,
              std::span<const Override> overrides) {
  const Locator locator(std::move(source_name), overrides);
  if (yaml.size() > kMaxScenarioBytes) fail(locator.source_name(), "", too_large());
  YAML::Node root;
  try {
    root = parse_screened(yaml);
  } catch (const YamlRejection& rejection) {
    fail(locator.at_mark(rejection.mark), "",
         rejection.syntax_error ? fmt::format("YAML syntax error: {}", rejection.message)
                                : rejection.message);
  }
  return read_root(root, locator, overrides);
}

/// The scenario of a parsed tree: `root` gets the overrides, then is read and
/// validated. Messages take their lines and columns from the tree's marks.
Scenario read_root(YAML::Node root, const Locator& locator, std::span<const Override> overrides) {
  if (root.IsNull()) {
    fail(locator.source_name(), "", "the scenario is empty (expected a map with at least 'name')");
  }
  if (!root.IsMap()) {
    fail(locator.at_mark(root.Mark()), "",
         fmt::format("expected a map of keys at the top level, got {}", describe_node(root)));
  }
  for (const Override& override_arg : overrides) apply_override(root, override_arg);

  const auto read = [&](LocationIndex& locations) {
    Reader reader(locator, locations);
    Scenario scenario;
    reader.read_document(root, [&] { describe_scenario(reader, scenario); });
    return scenario;
  };
  LocationIndex not_kept(false);
  Scenario scenario = read(not_kept);
  // Where `path` was read: the tree read again, this time keeping the locations.
  const auto location_of = [&](std::string_view path) {
    LocationIndex locations(true);
    read(locations);
    return locations.find(path).value_or(locator.source_name());
  };
  if (scenario.name.size() > kMaxNameLength) {
    fail(location_of("name"), "name",
         fmt::format("'{}' is longer than {} bytes (it names the output file)",
                     excerpt(scenario.name), kMaxNameLength));
  }

  try {
    validate(scenario);
  } catch (const ConfigError& error) {
    const std::string location = location_of(error.path());
    const std::string_view message = error.what();
    // validate()'s messages normally start with the path already.
    fail(location, message.starts_with(error.path()) ? "" : error.path(), message);
  }
  realise_spectra(scenario);  // once, from the final seed (SPEC §12.2)
  // validate() accepts any integer T/dt; beyond kMaxSteps it is no step count.
  if (const double steps = scenario.simulation.duration / scenario.simulation.dt;
      steps > kMaxSteps) {
    fail(location_of("simulation.duration"), "",
         fmt::format("simulation.duration / simulation.dt = {:g} / {:g} = {:.3g} steps, more "
                     "than the {:g} a run can take",
                     scenario.simulation.duration, scenario.simulation.dt, steps, kMaxSteps));
  }
  return scenario;
}

}  // namespace

Override parse_override(std::string_view text) {
  const std::size_t equals = text.find('=');
  if (equals == std::string_view::npos) {
    throw_one_line(fmt::format("--set {}: expected KEY=VALUE", excerpt(text)));
  }
  if (equals == 0) throw_one_line(fmt::format("--set {}: the key is empty", excerpt(text)));
  return {std::string(text.substr(0, equals)), std::string(text.substr(equals + 1))};
}

bool is_plain_number(std::string_view text) {
  return !text.empty() && text.find_first_not_of("0123456789+-.eE") == std::string_view::npos &&
         parse_number_text<double>(text).error == std::errc{};
}

Scenario load_scenario_file(const std::filesystem::path& path,
                            std::span<const Override> overrides) {
  const std::string name = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    throw ScenarioError(fmt::format("{}: scenario file not found", name));
  }
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError(fmt::format("{}: is a directory, not a scenario file", name));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(fmt::format("{}: cannot read the scenario file", name));
  // One byte more than accepted is enough to refuse, even from /dev/zero.
  // Read in pieces up to one byte past the limit: a scenario is a few KiB, and
  // /dev/zero must stop at the limit too.
  std::string text;
  std::array<char, 64 * 1024> piece;
  while (text.size() <= kMaxScenarioBytes &&
         in.read(piece.data(), static_cast<std::streamsize>(piece.size())).gcount() > 0) {
    text.append(piece.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw ScenarioError(fmt::format("{}: cannot read the scenario file", name));
  if (text.size() > kMaxScenarioBytes) {
    throw ScenarioError(fmt::format("{}: {}", name, too_large()));
  }
  return load(text, name, overrides);
}

Scenario load_scenario_string(std::string_view yaml, std::string_view source_name,
                              std::span<const Override> overrides) {
  return load(yaml, std::string(source_name), overrides);
}

/// The base text's tree, parsed once. Copied under the mutex: reading a yaml-cpp
/// map may update its bookkeeping, so two threads must not walk it at once.
struct ScenarioSource::Tree {
  YAML::Node root;
  std::mutex mutex;
};

namespace {

std::atomic<std::uint64_t> next_source_id{1};

/// A thread's copy of one ScenarioSource's tree, which the next scenario() on
/// that thread takes again: the top-level entries the last run's overrides
/// touched are copied afresh from the source's tree (removed where it has none),
/// and the rest stays as it is, since reading a tree leaves it as it was. A
/// run's overrides mostly touch one section (a gains grid: `controller`), so a
/// resolution copies that section rather than the whole tree (YAML::Clone of
/// case 3's: 0.47 M instructions of a resolution's 1.2 M). A run whose override
/// keys are the last run's, in the same order (every run of a sweep but the
/// first), copies nothing: its overrides set every value the last run's set,
/// and what a set leaves depends only on the key and the new value. Where the
/// last run's values left a structure that one of this run's keys cannot be
/// set in (a later override of a map replaced by a number), the failure reads
/// the text again, as any failure does. yaml-cpp frees a tree's nodes only
/// with the tree, so a copy serves kRunsPerCopy runs.
struct ThreadTree {
  static constexpr std::size_t kRunsPerCopy = 64;
  std::uint64_t source = 0;  // the ScenarioSource's id; 0: no copy
  /// Emplaced anew for each copy: assigning a YAML::Node makes the old tree
  /// take in the new one's nodes rather than free its own.
  std::optional<YAML::Node> root;
  std::vector<std::string> touched;  // top-level keys of the last run's overrides
  std::vector<std::string> keys;     // the last run's override keys, in order
  std::size_t runs = 0;

  [[nodiscard]] bool same_keys(std::span<const Override> overrides) const {
    return std::equal(
        overrides.begin(), overrides.end(), keys.begin(), keys.end(),
        [](const Override& given, const std::string& key) { return given.key == key; });
  }
};
thread_local ThreadTree thread_tree;

}  // namespace

ScenarioSource::ScenarioSource(std::string text, std::string source_name)
    : text_(std::move(text)), source_name_(std::move(source_name)), id_(next_source_id++) {
  if (text_.size() > kMaxScenarioBytes) return;
  try {
    auto tree = std::make_unique<Tree>();
    tree->root = parse_screened(text_);
    tree_ = std::move(tree);
  } catch (const YamlRejection&) {
    // No tree: every scenario() is load()'s, with its message.
  }
}

ScenarioSource::~ScenarioSource() = default;

Scenario ScenarioSource::scenario(std::span<const Override> overrides) const {
  if (!tree_) return load(text_, source_name_, overrides);
  ThreadTree& copy = thread_tree;
  const bool fresh = copy.source != id_ || copy.runs == ThreadTree::kRunsPerCopy;
  const bool same_keys = !fresh && copy.same_keys(overrides);
  if (!same_keys) {
    const std::scoped_lock lock(tree_->mutex);
    const YAML::Node& original = tree_->root;
    if (fresh) {
      copy.root.reset();
      copy.root.emplace(YAML::Clone(original));
      copy.source = id_;
      copy.runs = 0;
    } else {
      for (const std::string& key : copy.touched) {
        const YAML::Node entry = original[key];
        if (entry.IsDefined()) {
          (*copy.root)[key] = YAML::Clone(entry);  // the entry's node takes the copy's data
        } else {
          copy.root->remove(key);
        }
      }
    }
  }
  if (!same_keys) {
    copy.touched.clear();
    copy.keys.clear();
    for (const Override& override_arg : overrides) {
      copy.touched.push_back(override_arg.key.substr(0, override_arg.key.find('.')));
      copy.keys.push_back(override_arg.key);
    }
  }
  ++copy.runs;
  try {
    return read_root(*copy.root, Locator(source_name_, overrides), overrides);
  } catch (const ScenarioError&) {
    copy.source = 0;  // what a failed resolution left in the copy is not known
    // A copy has no marks: the text again gives the message its line and column.
    return load(text_, source_name_, overrides);
  } catch (...) {
    copy.source = 0;
    throw;
  }
}

std::string key_suggestion(std::string_view typed, const std::vector<std::string>& valid) {
  return suggestion(typed, valid);
}

}  // namespace quadsim::io
