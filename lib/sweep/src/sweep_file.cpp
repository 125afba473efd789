// The sweep file: strict reading into SweepSpec.
#include "quadsim/sweep/sweep_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/yaml_reader.hpp"
#include "yaml_text.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using detail::flow_text;
using io::ScenarioError;

const std::vector<std::string> kTopLevelKeys = {"base", "set",    "grid",
                                                "zip",  "random", "seeds",
                                                "statistics"};
const std::vector<std::string> kStatisticsKeys = {"paired"};
const std::vector<std::string> kRandomKeys = {"samples", "seed", "params"};
const std::vector<std::string> kSpacingKeys = {"linspace", "logspace"};
const std::vector<std::string> kDistributionKeys = {"uniform", "loguniform"};

class SweepReader : StrictReader {
 public:
  SweepReader(std::string source_name, fs::path base_directory)
      : StrictReader(std::move(source_name), std::move(base_directory), "sweep file",
                     "is set by the sweep for each run (DIR/runs/...)") {}

  SweepSpec read(const YAML::Node& root) {
    if (!root.IsMap()) {
      fail(root, "",
           fmt::format("expected a map with 'base' and the axes, got {}", describe_node(root)));
    }
    SweepSpec spec;
    spec.source_name = source_name();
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
    claim_key_as(member, std::string(kSeedKey), "seeds");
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
        const bool elsewhere = claimed(key);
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
  const YAML::Node root =
      parse_root(yaml, source_name, "the sweep file is empty (expected at least 'base')");
  return SweepReader(std::string(source_name), base_directory).read(root);
}

SweepSpec load_sweep_file(const std::filesystem::path& path) {
  return parse_sweep(read_driver_file(path, "sweep file"), path.string(), path.parent_path());
}

}  // namespace quadsim::sweep
