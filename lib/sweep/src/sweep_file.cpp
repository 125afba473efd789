// The sweep file: strict reading into SweepSpec.
#include "quadsim/sweep/sweep_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <system_error>
#include <utility>

#include "quadsim/io/scenario_yaml.hpp"
#include "yaml_text.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using detail::flow_text;
using io::ScenarioError;

/// A sweep file is a few hundred bytes; refuse what cannot be one.
constexpr std::uintmax_t kMaxSweepFileBytes = std::uintmax_t{1} << 20;
/// linspace/logspace counts and random samples beyond this are mistakes.
constexpr std::uint64_t kMaxCount = 10'000'000;

const std::vector<std::string> kTopLevelKeys = {"base", "set",    "grid",
                                                "zip",  "random", "seeds",
                                                "statistics"};
const std::vector<std::string> kStatisticsKeys = {"paired"};
const std::vector<std::string> kRandomKeys = {"samples", "seed", "params"};
const std::vector<std::string> kSpacingKeys = {"linspace", "logspace"};
const std::vector<std::string> kDistributionKeys = {"uniform", "loguniform"};

std::optional<double> parse_finite(std::string_view text) {
  if (text.starts_with('+')) text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

/// `text` as one line of at most `longest` bytes and its length: control bytes as
/// \xNN, since a message is one line (yaml-cpp quotes an offending newline, and
/// a value may span lines; both found by fuzz_sweep_file).
std::string one_line(std::string_view text, std::size_t longest) {
  std::string line;
  std::size_t used = 0;
  for (; used < text.size() && line.size() < longest; ++used) {
    const auto byte = static_cast<unsigned char>(text[used]);
    line += byte < 0x20 || byte == 0x7f ? fmt::format("\\x{:02x}", byte) : std::string(1, text[used]);
  }
  if (used < text.size()) line += fmt::format("... ({} bytes)", text.size());
  return line;
}

/// Messages show at most this much of a value, as the scenario loader's do.
constexpr std::size_t kLongestValueExcerpt = 40;
constexpr std::size_t kLongestParserMessage = 120;
constexpr std::size_t kLongestPath = 200;
constexpr std::size_t kLongestMessage = 800;

std::string describe_node(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.IsScalar()) return fmt::format("'{}'", one_line(node.Scalar(), kLongestValueExcerpt));
  return "nothing";
}

struct Member {
  std::string name;
  YAML::Node key;
  YAML::Node value;
};

class SweepReader {
 public:
  SweepReader(std::string source_name, fs::path base_directory)
      : source_name_(std::move(source_name)), base_directory_(std::move(base_directory)) {}

  SweepSpec read(const YAML::Node& root) {
    if (!root.IsMap()) {
      fail(root, "",
           fmt::format("expected a map with 'base' and the axes, got {}", describe_node(root)));
    }
    SweepSpec spec;
    spec.source_name = source_name_;
    std::optional<Member> base;
    std::optional<Axis> seeds;
    std::optional<Member> statistics;
    for (const Member& member : members(root, "", kTopLevelKeys)) {
      if (member.name == "base") base = member;
      if (member.name == "set") spec.set = fixed_settings(member.value);
      if (member.name == "grid") spec.grid = axes(member.value, "grid");
      if (member.name == "zip") spec.zip = zipped_axes(member.value);
      if (member.name == "random") spec.random = random_spec(member.value);
      if (member.name == "seeds") seeds = seed_axis(member);
      if (member.name == "statistics") statistics = member;
    }
    if (!base) fail(root, "base", "required key is missing (the scenario the sweep varies)");
    spec.base = base_path(base->value);
    // After the grid wherever `seeds` is written: the seed axis varies fastest of the grid.
    if (seeds) spec.grid.push_back(std::move(*seeds));
    if (statistics) spec.statistics = statistics_spec(statistics->value, spec);
    return spec;
  }

 private:
  [[nodiscard]] std::string at(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) return source_name_;
    return fmt::format("{}:{}:{}", source_name_, mark.line + 1, mark.column + 1);
  }

  [[noreturn]] void fail(const YAML::Node& node, std::string_view path,
                         std::string_view message) const {
    // Keys and paths come from the file, and may hold newlines or run long.
    const std::string text = path.empty() ? std::string(message)
                                          : fmt::format("{}: {}", one_line(path, kLongestPath), message);
    throw ScenarioError(fmt::format("{}: {}", at(node), one_line(text, kLongestMessage)));
  }

  /// The entries of `map` (null reads as empty) in file order; a repeated key, a
  /// key that is not a name, or one outside `allowed` (when given) is an error.
  std::vector<Member> members(const YAML::Node& map, std::string_view path,
                              const std::vector<std::string>& allowed) const {
    if (map.IsNull()) return {};
    if (!map.IsMap()) fail(map, path, fmt::format("expected a map, got {}", describe_node(map)));
    std::vector<Member> found;
    for (const auto& entry : map) {
      if (!is_plain_scalar(entry.first)) fail(entry.first, path, "expected a key name");
      const std::string name = entry.first.Scalar();
      const std::string key_path = path.empty() ? name : fmt::format("{}.{}", path, name);
      for (const Member& earlier : found) {
        if (earlier.name == name) {
          fail(entry.first, key_path,
               fmt::format("duplicate key (first given at line {})", earlier.key.Mark().line + 1));
        }
      }
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        fail(entry.first, key_path, "unknown key" + io::key_suggestion(name, allowed));
      }
      found.push_back({name, entry.first, entry.second});
    }
    return found;
  }

  [[nodiscard]] double number(const YAML::Node& node, std::string_view path) const {
    const std::optional<double> value =
        is_plain_scalar(node) ? parse_finite(node.Scalar()) : std::nullopt;
    if (!value)
      fail(node, path, fmt::format("expected a finite number, got {}", describe_node(node)));
    return *value;
  }

  [[nodiscard]] std::uint64_t count(const YAML::Node& node, std::string_view path,
                                    std::uint64_t minimum,
                                    std::uint64_t maximum = kMaxCount) const {
    std::uint64_t value = 0;
    const std::string text = is_plain_scalar(node) ? node.Scalar() : std::string();
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || error != std::errc{} || end != text.data() + text.size()) {
      fail(node, path, fmt::format("expected a whole number, got {}", describe_node(node)));
    }
    if (value < minimum || value > maximum) {
      fail(node, path, fmt::format("{} is out of range [{}, {}]", value, minimum, maximum));
    }
    return value;
  }

  /// A dotted scenario key: non-empty segments; not output.file, which the sweep
  /// sets per run; given once across set, grid, zip and random.
  void claim_key(const Member& member, std::string_view section) {
    const std::string path = fmt::format("{}.{}", section, member.name);
    if (member.name.empty() || member.name.front() == '.' || member.name.back() == '.' ||
        member.name.find("..") != std::string::npos) {
      fail(member.key, path, "expected a dotted scenario key such as controller.k1");
    }
    if (member.name == "output" || member.name == "output.file" ||
        member.name.starts_with("output.file.")) {
      fail(member.key, path, "output.file is set by the sweep for each run (DIR/runs/...)");
    }
    const auto [it, inserted] = claimed_.emplace(member.name, at(member.key));
    if (!inserted) fail(member.key, path, fmt::format("also given at {}", it->second));
  }

  std::vector<Axis> fixed_settings(const YAML::Node& map) {
    std::vector<Axis> settings;
    for (const Member& member : members(map, "set", {})) {
      claim_key(member, "set");
      if (member.value.IsNull()) fail(member.value, "set." + member.name, "expected a value");
      settings.push_back(
          {member.name, at(member.key), {{flow_text(member.value), at(member.value)}}});
    }
    return settings;
  }

  std::vector<Axis> axes(const YAML::Node& map, std::string_view section) {
    std::vector<Axis> result;
    for (const Member& member : members(map, section, {})) {
      claim_key(member, section);
      result.push_back(axis(member, fmt::format("{}.{}", section, member.name)));
    }
    return result;
  }

  /// A list of values, {linspace: [first, last, count]} or {logspace: [...]}.
  Axis axis(const Member& member, const std::string& path) const {
    Axis result{member.name, at(member.key), {}};
    const YAML::Node& node = member.value;
    if (node.IsSequence()) {
      if (node.size() == 0) fail(node, path, "the list of values is empty");
      for (const auto& item : node) {
        if (item.IsNull()) fail(item, path, "expected a value, got nothing");
        result.values.push_back({flow_text(item), at(item)});
      }
      return result;
    }
    const std::string expected =
        "expected a list of values, {linspace: [first, last, count]} or "
        "{logspace: [first, last, count]}";
    if (!node.IsMap() || node.size() != 1) {
      fail(node, path,
           fmt::format("{}, got {}{}", expected, describe_node(node),
                       node.IsScalar() ? " (a single value belongs in 'set')" : ""));
    }
    const Member spacing = members(node, path, kSpacingKeys).front();
    const std::string spacing_path = fmt::format("{}.{}", path, spacing.name);
    const YAML::Node& bounds = spacing.value;
    if (!bounds.IsSequence() || bounds.size() != 3) {
      fail(bounds, spacing_path,
           fmt::format("expected [first, last, count], got {}", describe_node(bounds)));
    }
    const double first = number(bounds[0], spacing_path);
    const double last = number(bounds[1], spacing_path);
    const auto n = static_cast<std::size_t>(count(bounds[2], spacing_path, 1));
    const bool logarithmic = spacing.name == "logspace";
    if (logarithmic && (first <= 0.0 || last <= 0.0)) {
      fail(bounds, spacing_path,
           fmt::format("first = {} and last = {} must both be > 0 (logspace takes the endpoint "
                       "values, not exponents)",
                       first, last));
    }
    for (const double value : logarithmic ? logspace(first, last, n) : linspace(first, last, n)) {
      result.values.push_back({fmt::format("{}", value), at(spacing.value)});
    }
    return result;
  }

  std::vector<Axis> zipped_axes(const YAML::Node& map) {
    std::vector<Axis> zipped = axes(map, "zip");
    for (const Axis& axis : zipped) {
      if (axis.values.size() != zipped.front().values.size()) {
        throw ScenarioError(fmt::format(
            "{}: zip.{}: has {} values but zip.{} has {} (zip axes vary together and need "
            "equal lengths)",
            axis.location, one_line(axis.key, kLongestPath), axis.values.size(),
            one_line(zipped.front().key, kLongestPath), zipped.front().values.size()));
      }
    }
    return zipped;
  }

  RandomSpec random_spec(const YAML::Node& map) {
    RandomSpec spec;
    std::optional<Member> params;
    for (const Member& member : members(map, "random", kRandomKeys)) {
      if (member.name == "samples") {
        spec.samples = static_cast<std::size_t>(count(member.value, "random.samples", 0));
      }
      if (member.name == "seed") {
        spec.seed = count(member.value, "random.seed", 0, UINT64_MAX);
      }
      if (member.name == "params") params = member;
    }
    if (params) {
      for (const Member& member : members(params->value, "random.params", {})) {
        claim_key(member, "random.params");
        spec.parameters.push_back(random_parameter(member));
      }
    }
    if (spec.samples > 0 && spec.parameters.empty()) {
      fail(map, "random.samples", "is > 0 but random.params names no parameter to draw");
    }
    return spec;
  }

  RandomParameter random_parameter(const Member& member) const {
    const std::string path = fmt::format("random.params.{}", member.name);
    if (!member.value.IsMap() || member.value.size() != 1) {
      fail(member.value, path,
           fmt::format("expected {{uniform: [low, high]}} or "
                       "{{loguniform: [low, high]}}, got {}",
                       describe_node(member.value)));
    }
    const Member law = members(member.value, path, kDistributionKeys).front();
    const std::string law_path = fmt::format("{}.{}", path, law.name);
    if (!law.value.IsSequence() || law.value.size() != 2) {
      fail(law.value, law_path,
           fmt::format("expected [low, high], got {}", describe_node(law.value)));
    }
    RandomParameter parameter;
    parameter.key = member.name;
    parameter.location = at(member.key);
    parameter.distribution =
        law.name == "uniform" ? Distribution::uniform : Distribution::loguniform;
    parameter.low = number(law.value[0], law_path);
    parameter.high = number(law.value[1], law_path);
    if (!(parameter.low < parameter.high)) {
      fail(law.value, law_path,
           fmt::format("low = {} must be below high = {}", parameter.low, parameter.high));
    }
    if (parameter.distribution == Distribution::loguniform && parameter.low <= 0.0) {
      fail(law.value, law_path, fmt::format("low = {} must be > 0 for loguniform", parameter.low));
    }
    return parameter;
  }

  /// `seeds: N`: the grid axis `seed` (SPEC §12.1) taking 1, 2, ..., N.
  Axis seed_axis(const Member& member) {
    const auto [it, inserted] = claimed_.emplace(std::string(kSeedKey), at(member.key));
    if (!inserted) fail(member.key, "seeds", fmt::format("seed is also given at {}", it->second));
    const std::uint64_t count_of_seeds = count(member.value, "seeds", 1);
    Axis result{std::string(kSeedKey), at(member.key), {}};
    for (std::uint64_t seed = 1; seed <= count_of_seeds; ++seed) {
      result.values.push_back({fmt::format("{}", seed), at(member.value)});
    }
    return result;
  }

  /// `statistics: {paired: KEY}`: KEY must be a grid axis with two values or more.
  StatisticsSpec statistics_spec(const YAML::Node& map, const SweepSpec& spec) const {
    StatisticsSpec result;
    for (const Member& member : members(map, "statistics", kStatisticsKeys)) {
      const YAML::Node& node = member.value;
      if (!is_plain_scalar(node) || node.Scalar().empty()) {
        fail(node, "statistics.paired",
             fmt::format("expected a swept key such as controller.switching, got {}",
                         describe_node(node)));
      }
      const std::string key = node.Scalar();
      if (key == kSeedKey) {
        fail(node, "statistics.paired",
             "seed is what pairs the runs; name the key to compare along, such as "
             "controller.switching");
      }
      const auto axis = std::find_if(spec.grid.begin(), spec.grid.end(),
                                     [&](const Axis& a) { return a.key == key; });
      if (axis == spec.grid.end()) {
        const bool elsewhere = claimed_.contains(key);
        std::vector<std::string> grid_keys;
        for (const Axis& a : spec.grid) {
          if (a.key != kSeedKey) grid_keys.push_back(a.key);
        }
        fail(node, "statistics.paired",
             fmt::format("'{}' is {} (grid keys: {})", key,
                         elsewhere ? "not a grid axis: a paired comparison needs the other keys "
                                     "to repeat for each of its values"
                                   : "not swept",
                         grid_keys.empty() ? std::string("none")
                                           : fmt::format("{}", fmt::join(grid_keys, ", "))));
      }
      if (axis->values.size() < 2) {
        fail(node, "statistics.paired",
             fmt::format("'{}' takes a single value: there is nothing to compare", key));
      }
      result.paired = key;
      result.paired_location = at(node);
    }
    result.requested = true;
    return result;
  }

  [[nodiscard]] fs::path base_path(const YAML::Node& node) const {
    if (!node.IsScalar() || node.Scalar().empty()) {
      fail(node, "base",
           fmt::format("expected the path of a scenario file, got {}", describe_node(node)));
    }
    const fs::path given = node.Scalar();
    const fs::path resolved =
        given.is_absolute() ? given : (base_directory_ / given).lexically_normal();
    std::error_code error;
    if (!fs::is_regular_file(resolved, error)) {
      fail(node, "base",
           fmt::format("scenario file '{}' not found (relative to the sweep file: "
                       "'{}')",
                       one_line(node.Scalar(), kLongestPath),
                       one_line(resolved.string(), kLongestPath)));
    }
    return resolved;
  }

  std::string source_name_;
  fs::path base_directory_;
  std::map<std::string, std::string> claimed_;  // key -> where it was first given
};

}  // namespace

std::vector<double> linspace(double first, double last, std::size_t count) {
  std::vector<double> values(count, first);
  for (std::size_t i = 1; i < count; ++i) {
    values[i] = first + (last - first) * (static_cast<double>(i) / static_cast<double>(count - 1));
  }
  if (count > 1) values.back() = last;
  return values;
}

std::vector<double> logspace(double first, double last, std::size_t count) {
  std::vector<double> values(count, first);
  for (std::size_t i = 1; i < count; ++i) {
    values[i] =
        first * std::pow(last / first, static_cast<double>(i) / static_cast<double>(count - 1));
  }
  if (count > 1) values.back() = last;
  return values;
}

SweepSpec parse_sweep(std::string_view yaml, std::string_view source_name,
                      const std::filesystem::path& base_directory) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::ParserException& error) {
    throw ScenarioError(fmt::format("{}:{}:{}: YAML syntax error: {}", source_name,
                                    error.mark.line + 1, error.mark.column + 1,
                                    one_line(error.msg, kLongestParserMessage)));
  }
  if (root.IsNull()) {
    throw ScenarioError(
        fmt::format("{}: the sweep file is empty (expected at least 'base')", source_name));
  }
  return SweepReader(std::string(source_name), base_directory).read(root);
}

SweepSpec load_sweep_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    throw ScenarioError(fmt::format("{}: sweep file not found", name));
  }
  if (fs::file_size(path, error) > kMaxSweepFileBytes) {
    throw ScenarioError(
        fmt::format("{}: larger than {} bytes; not a sweep file", name, kMaxSweepFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw ScenarioError(fmt::format("{}: cannot read the sweep file", name));
  return parse_sweep(text, name, path.parent_path());
}

}  // namespace quadsim::sweep
