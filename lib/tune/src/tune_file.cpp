// The tuning file (SPEC §14.1): strict reading into TuneSpec, with the sweep
// file's reader (quadsim/sweep/yaml_reader.hpp).
#include "quadsim/tune/tune_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/summary.hpp"
#include "quadsim/sweep/yaml_reader.hpp"

namespace quadsim::tune {
namespace {

namespace fs = std::filesystem;
using sweep::describe_node;
using sweep::is_plain_scalar;
using sweep::Member;

const std::vector<std::string> kTopLevelKeys = {
    "base",      "set",       "parameters",  "seeds",    "objective",
    "objectives", "direction", "aggregate", "constraints", "algorithm"};
const std::vector<std::string> kBoundsKeys = {"bounds", "scale"};
const std::vector<std::string> kScales = {"linear", "log"};
const std::vector<std::string> kDirections = {"minimize", "maximize"};
const std::vector<std::string> kAggregates = {"mean", "max"};
const std::vector<std::string> kAlgorithmKeys = {"name", "population", "generations", "seed"};
const std::vector<std::string> kSingleObjective = {"cmaes", "xnes", "pso_gen", "sade"};
const std::vector<std::string> kTwoObjectives = {"nsga2"};
constexpr std::uint64_t kMaxSeeds = 10'000;
constexpr std::uint64_t kMaxPopulation = 100'000;
constexpr std::uint64_t kMaxGenerations = 1'000'000;

/// The smallest population taken, so that pagmo2's evolve() never refuses one
/// after the folder is written: cmaes and xnes 5 (pagmo2 2.18's cmaes refuses
/// fewer), sade 7 (its DE variants draw up to 7 members), a swarm of 2, and
/// nsga2 8 in multiples of 4 (SPEC §14.1).
unsigned smallest_population(const std::string& algorithm) {
  if (algorithm == "cmaes") return 5;
  if (algorithm == "xnes") return 5;
  if (algorithm == "sade") return 7;
  if (algorithm == "pso_gen") return 2;
  return 8;  // nsga2
}

std::string trimmed(std::string_view text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

class TuneReader {
 public:
  TuneReader(std::string source_name, fs::path base_directory)
      : reader_(std::move(source_name), std::move(base_directory), "tuning file",
                "is not a tuning key: candidates run metrics only, and best.yaml keeps the "
                "base's") {}

  TuneSpec read(const YAML::Node& root) {
    if (!root.IsMap()) {
      reader_.fail(root, "",
                   fmt::format("expected a map with 'base', 'parameters' and 'objective', got {}",
                               describe_node(root)));
    }
    TuneSpec spec;
    spec.source_name = reader_.source_name();
    std::optional<Member> base, parameters, seeds, objective, objectives, direction, aggregate,
        constraints, algorithm;
    for (const Member& member : reader_.members(root, "", kTopLevelKeys)) {
      if (member.name == "base") base = member;
      if (member.name == "set") spec.set = reader_.fixed_settings(member.value);
      if (member.name == "parameters") parameters = member;
      if (member.name == "seeds") seeds = member;
      if (member.name == "objective") objective = member;
      if (member.name == "objectives") objectives = member;
      if (member.name == "direction") direction = member;
      if (member.name == "aggregate") aggregate = member;
      if (member.name == "constraints") constraints = member;
      if (member.name == "algorithm") algorithm = member;
    }
    if (!base) reader_.fail(root, "base", "required key is missing (the scenario to tune)");
    spec.base = reader_.base_path(base->value);
    if (seeds) {
      reader_.claim_key_as(*seeds, std::string(sweep::kSeedKey), "seeds");
      spec.seeds = reader_.count(seeds->value, "seeds", 1, kMaxSeeds);
    }
    if (!parameters) {
      reader_.fail(root, "parameters", "required key is missing (the keys to search, with bounds)");
    }
    spec.parameters = read_parameters(parameters->value);

    if (objective && objectives) {
      reader_.fail(objectives->key, "objectives",
                   fmt::format("give one of 'objective' (given at {}) and 'objectives'",
                               reader_.at(objective->key)));
    }
    if (objective) {
      spec.objectives.push_back(metric(objective->value, "objective"));
      spec.objective_locations.push_back(reader_.at(objective->value));
    } else if (objectives) {
      read_objectives(objectives->value, spec);
    } else {
      reader_.fail(root, "objective",
                   "required key is missing (a metric such as tracking.z.ISE, or 'objectives' "
                   "with two)");
    }
    if (direction) {
      spec.direction = choice(direction->value, "direction", kDirections) == "maximize"
                           ? Direction::maximize
                           : Direction::minimize;
      if (spec.direction == Direction::maximize && spec.objectives.size() == 2) {
        reader_.fail(direction->value, "direction",
                     "maximize takes one objective; a front of two is searched minimising both");
      }
    }
    if (aggregate) {
      spec.aggregate = choice(aggregate->value, "aggregate", kAggregates) == "max"
                           ? Aggregate::max
                           : Aggregate::mean;
    }
    if (constraints) spec.constraints = read_constraints(constraints->value);
    spec.algorithm = read_algorithm(algorithm, spec, objective ? *objective : *objectives);
    return spec;
  }

 private:
  std::string choice(const YAML::Node& node, std::string_view path,
                     const std::vector<std::string>& allowed) const {
    if (!is_plain_scalar(node)) {
      reader_.fail(node, path,
                   fmt::format("expected one of {}, got {}", fmt::join(allowed, ", "),
                               describe_node(node)));
    }
    const std::string& value = node.Scalar();
    if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
      reader_.fail(node, path,
                   fmt::format("'{}' is not a valid choice{}", sweep::one_line(value, 40),
                               io::key_suggestion(value, allowed)));
    }
    return value;
  }

  /// A metric as summary.csv names it (table.name.metric), which every run reports.
  std::string metric(const YAML::Node& node, std::string_view path) const {
    if (!is_plain_scalar(node)) {
      reader_.fail(node, path,
                   fmt::format("expected a metric such as tracking.z.ISE, got {}",
                               describe_node(node)));
    }
    const std::string name = trimmed(node.Scalar());
    check_metric(node, path, name);
    return name;
  }

  void check_metric(const YAML::Node& node, std::string_view path, const std::string& name) const {
    const std::vector<std::string>& known = sweep::metric_columns();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      reader_.fail(node, path,
                   fmt::format("'{}' is not a metric that a run reports (table.name.metric, as "
                               "summary.csv names them){}",
                               sweep::one_line(name, 60), io::key_suggestion(name, known)));
    }
  }

  void read_objectives(const YAML::Node& node, TuneSpec& spec) const {
    if (!node.IsSequence() || node.size() != 2) {
      reader_.fail(node, "objectives",
                   fmt::format("expected a list of two metrics (a Pareto front), got {}{}",
                               describe_node(node),
                               node.IsSequence() ? fmt::format(" of {}", node.size()) : ""));
    }
    for (const auto& item : node) {
      spec.objectives.push_back(metric(item, "objectives"));
      spec.objective_locations.push_back(reader_.at(item));
    }
    if (spec.objectives[0] == spec.objectives[1]) {
      reader_.fail(node[1], "objectives", "names the same metric twice");
    }
  }

  std::vector<Parameter> read_parameters(const YAML::Node& map) {
    const std::vector<Member> members = reader_.members(map, "parameters", {});
    if (members.empty() || members.size() > kMaxParameters) {
      reader_.fail(map, "parameters",
                   fmt::format("expected 1 to {} keys with their bounds, got {}", kMaxParameters,
                               members.size()));
    }
    std::vector<Parameter> parameters;
    for (const Member& member : members) {
      const std::string path = "parameters." + member.name;
      if (member.name == sweep::kSeedKey) {
        reader_.fail(member.key, path,
                     "the seed is not searched: 'seeds: N' flies every candidate over seeds 1..N");
      }
      reader_.claim_key(member, "parameters");
      parameters.push_back(parameter(member, path));
    }
    return parameters;
  }

  /// [lo, hi] or {bounds: [lo, hi], scale: linear|log}.
  Parameter parameter(const Member& member, const std::string& path) const {
    Parameter result;
    result.key = member.name;
    result.location = reader_.at(member.key);
    YAML::Node bounds = member.value;
    std::string bounds_path = path;
    if (member.value.IsMap()) {
      std::optional<Member> given;
      for (const Member& entry : reader_.members(member.value, path, kBoundsKeys)) {
        if (entry.name == "bounds") given = entry;
        if (entry.name == "scale") {
          result.scale = choice(entry.value, path + ".scale", kScales) == "log" ? Scale::log
                                                                                 : Scale::linear;
        }
      }
      if (!given) reader_.fail(member.value, path + ".bounds", "required key is missing");
      bounds = given->value;
      bounds_path = path + ".bounds";
    }
    if (!bounds.IsSequence() || bounds.size() != 2) {
      reader_.fail(bounds, bounds_path,
                   fmt::format("expected [low, high] or {{bounds: [low, high], scale: log}}, got {}",
                               describe_node(bounds)));
    }
    result.low = reader_.number(bounds[0], bounds_path);
    result.high = reader_.number(bounds[1], bounds_path);
    if (!(result.low < result.high)) {
      reader_.fail(bounds, bounds_path,
                   fmt::format("low = {} must be below high = {}", result.low, result.high));
    }
    if (result.scale == Scale::log && result.low <= 0.0) {
      reader_.fail(bounds, bounds_path,
                   fmt::format("low = {} must be > 0 with scale: log", result.low));
    }
    return result;
  }

  std::vector<Constraint> read_constraints(const YAML::Node& node) const {
    if (node.IsNull()) return {};
    if (!node.IsSequence()) {
      reader_.fail(node, "constraints",
                   fmt::format("expected a list such as [\"control.U1.max_abs <= 20\"], got {}",
                               describe_node(node)));
    }
    std::vector<Constraint> constraints;
    for (const auto& item : node) {
      const std::string expected = "expected \"METRIC <= NUMBER\" or \"METRIC >= NUMBER\"";
      if (!item.IsScalar()) {
        reader_.fail(item, "constraints", fmt::format("{}, got {}", expected, describe_node(item)));
      }
      const std::string& text = item.Scalar();
      const std::size_t at_most = text.find("<=");
      const std::size_t at_least = text.find(">=");
      if ((at_most == std::string::npos) == (at_least == std::string::npos)) {
        reader_.fail(item, "constraints", fmt::format("{}, got {}", expected, describe_node(item)));
      }
      const std::size_t op = at_most != std::string::npos ? at_most : at_least;
      Constraint constraint;
      constraint.metric = trimmed(std::string_view(text).substr(0, op));
      constraint.at_most = at_most != std::string::npos;
      constraint.text = text;
      constraint.location = reader_.at(item);
      check_metric(item, "constraints", constraint.metric);
      const std::optional<double> bound =
          sweep::parse_finite(trimmed(std::string_view(text).substr(op + 2)));
      if (!bound) {
        reader_.fail(item, "constraints",
                     fmt::format("{}: the bound is not a finite number", describe_node(item)));
      }
      constraint.bound = *bound;
      constraints.push_back(std::move(constraint));
    }
    return constraints;
  }

  Algorithm read_algorithm(const std::optional<Member>& member, const TuneSpec& spec,
                           const Member& objective) const {
    Algorithm algorithm;
    const bool front = spec.objectives.size() == 2;
    algorithm.name = front ? "nsga2" : "cmaes";
    algorithm.location = reader_.at(member ? member->key : objective.key);
    algorithm.name_location = algorithm.population_location = algorithm.location;
    std::optional<Member> population;
    if (member) {
      for (const Member& entry : reader_.members(member->value, "algorithm", kAlgorithmKeys)) {
        const std::string path = "algorithm." + entry.name;
        if (entry.name == "name") {
          std::vector<std::string> all = kSingleObjective;
          all.insert(all.end(), kTwoObjectives.begin(), kTwoObjectives.end());
          algorithm.name = choice(entry.value, path, all);
          algorithm.name_location = reader_.at(entry.value);
          const std::vector<std::string>& fitting = front ? kTwoObjectives : kSingleObjective;
          if (std::find(fitting.begin(), fitting.end(), algorithm.name) == fitting.end()) {
            reader_.fail(entry.value, path,
                         fmt::format("{} does not take {} objective{} (use {})", algorithm.name,
                                     front ? "two" : "one", front ? "s" : "",
                                     fmt::join(fitting, ", ")));
          }
        }
        if (entry.name == "population") population = entry;
        if (entry.name == "generations") {
          algorithm.generations =
              static_cast<unsigned>(reader_.count(entry.value, path, 1, kMaxGenerations));
        }
        if (entry.name == "seed") {
          algorithm.seed = static_cast<std::uint32_t>(reader_.count(entry.value, path, 0, UINT32_MAX));
        }
      }
    }
    if (population) {
      const std::string path = "algorithm.population";
      algorithm.population = static_cast<unsigned>(reader_.count(
          population->value, path, smallest_population(algorithm.name), kMaxPopulation));
      algorithm.population_location = reader_.at(population->value);
      if (algorithm.name == "nsga2" && algorithm.population % 4 != 0) {
        reader_.fail(population->value, path,
                     fmt::format("nsga2 needs a multiple of 4, got {}", algorithm.population));
      }
    }
    return algorithm;
  }

  sweep::StrictReader reader_;
};

}  // namespace

double Parameter::value(double u) const {
  if (u <= 0.0) return low;
  if (u >= 1.0) return high;
  if (scale == Scale::linear) return low + u * (high - low);
  const double log_low = std::log(low);
  return std::exp(log_low + u * (std::log(high) - log_low));
}

std::vector<std::string> TuneSpec::recorded_metrics() const {
  std::vector<std::string> metrics = objectives;
  for (const Constraint& constraint : constraints) {
    if (std::find(metrics.begin(), metrics.end(), constraint.metric) == metrics.end()) {
      metrics.push_back(constraint.metric);
    }
  }
  return metrics;
}

TuneSpec parse_tune(std::string_view yaml, std::string_view source_name,
                    const std::filesystem::path& base_directory) {
  const YAML::Node root = sweep::parse_root(
      yaml, source_name, "the tuning file is empty (expected 'base', 'parameters', 'objective')");
  return TuneReader(std::string(source_name), base_directory).read(root);
}

TuneSpec load_tune_file(const std::filesystem::path& path) {
  return parse_tune(sweep::read_driver_file(path, "tuning file"), path.string(),
                    path.parent_path());
}

std::string resolved_yaml(const TuneSpec& spec) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "base" << YAML::Value << spec.base.string();
  out << YAML::Key << "set" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const sweep::Axis& setting : spec.set) {
    out << YAML::Key << setting.key << YAML::Value << setting.values.front().text;
  }
  out << YAML::EndMap;
  out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (const Parameter& parameter : spec.parameters) {
    out << YAML::Key << parameter.key << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "bounds" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << io::g17(parameter.low) << io::g17(parameter.high) << YAML::EndSeq;
    out << YAML::Key << "scale" << YAML::Value
        << (parameter.scale == Scale::log ? "log" : "linear") << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (spec.seeds > 0) out << YAML::Key << "seeds" << YAML::Value << spec.seeds;
  if (spec.objectives.size() == 1) {
    out << YAML::Key << "objective" << YAML::Value << spec.objectives.front();
  } else {
    out << YAML::Key << "objectives" << YAML::Value << YAML::Flow << spec.objectives;
  }
  out << YAML::Key << "direction" << YAML::Value
      << (spec.direction == Direction::maximize ? "maximize" : "minimize");
  out << YAML::Key << "aggregate" << YAML::Value
      << (spec.aggregate == Aggregate::max ? "max" : "mean");
  out << YAML::Key << "constraints" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const Constraint& constraint : spec.constraints) {
    out << YAML::DoubleQuoted
        << fmt::format("{} {} {}", constraint.metric, constraint.at_most ? "<=" : ">=",
                       io::g17(constraint.bound));
  }
  out << YAML::EndSeq;
  const Algorithm& algorithm = spec.algorithm;
  out << YAML::Key << "algorithm" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << algorithm.name;
  out << YAML::Key << "population" << YAML::Value << algorithm.population;
  out << YAML::Key << "generations" << YAML::Value << algorithm.generations;
  out << YAML::Key << "seed" << YAML::Value << algorithm.seed << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace quadsim::tune
