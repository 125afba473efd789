// The tuning file (SPEC §14.1): a base scenario, fixed overrides, the numeric
// keys searched within bounds, the metric(s) to minimise or maximise, the
// constraints and the pagmo2 algorithm. Read strictly, like the sweep file:
// every error is an io::ScenarioError naming file:line:col and the key path.
//
//   base: ../case3.yaml
//   set: {simulation.duration: 5}
//   parameters:
//     controller.k1: [0.1, 4.0]
//     controller.boundary_layer: {bounds: [1.0e-3, 1.0], scale: log}
//   seeds: 8
//   objective: tracking.z.ISE          # or objectives: [A, B]
//   direction: minimize                # or maximize (one objective)
//   aggregate: mean                    # or max, over the seeds
//   constraints: ["control.U1.max_abs <= 20"]
//   algorithm: {name: cmaes, population: 16, generations: 30, seed: 1}
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/sweep/sweep_file.hpp"

namespace quadsim::tune {

inline constexpr std::size_t kMaxParameters = 32;

enum class Scale { linear, log };
enum class Direction { minimize, maximize };
enum class Aggregate { mean, max };

/// A searched key and its bounds; the search runs on u in [0, 1] (SPEC §14.1).
struct Parameter {
  std::string key;
  std::string location;  // "file:line:col" of the key
  double low = 0.0;
  double high = 0.0;
  Scale scale = Scale::linear;

  /// lo + u (hi - lo), or exp(log lo + u (log hi - log lo)); u = 0 and 1 give
  /// the bounds exactly.
  [[nodiscard]] double value(double u) const;
};

/// "METRIC <= BOUND" or "METRIC >= BOUND", on the metric aggregated over seeds.
struct Constraint {
  std::string metric;  // table.name.metric, as summary.csv names it
  bool at_most = true;  // <=; false: >=
  double bound = 0.0;
  std::string text;      // as written
  std::string location;  // of the string
  [[nodiscard]] bool holds(double value) const { return at_most ? value <= bound : value >= bound; }
};

/// The algorithms of SPEC §14.1, with pagmo2's defaults for what the file does
/// not set.
struct Algorithm {
  std::string name;  // cmaes | xnes | pso_gen | sade | nsga2
  unsigned population = 16;
  unsigned generations = 30;
  std::uint32_t seed = 1;  // pagmo2 seeds its generators with 32 bits
  std::string location;    // of `algorithm` (or of the objective, when absent)
  std::string name_location;
  std::string population_location;
};

struct TuneSpec {
  std::string source_name;     // the tuning file as messages name it
  std::filesystem::path base;  // resolved against the tuning file's folder
  std::vector<sweep::Axis> set;
  std::vector<Parameter> parameters;
  std::size_t seeds = 0;  // 0: each candidate is one run with the base's seed
  std::vector<std::string> objectives;  // one or two
  std::vector<std::string> objective_locations;
  Direction direction = Direction::minimize;
  Aggregate aggregate = Aggregate::mean;
  std::vector<Constraint> constraints;
  Algorithm algorithm;

  /// The metric columns the evaluations record: the objectives, then the
  /// constraints' metrics not among them, each once, in file order.
  [[nodiscard]] std::vector<std::string> recorded_metrics() const;
};

/// Reads and checks a tuning file; `base` is resolved against its folder and
/// must exist. Throws io::ScenarioError.
TuneSpec load_tune_file(const std::filesystem::path& path);

/// The same from text; `base_directory` stands for the tuning file's folder.
TuneSpec parse_tune(std::string_view yaml, std::string_view source_name,
                    const std::filesystem::path& base_directory);

/// The tuning file as resolved (every key, defaults filled in, numbers with
/// 17 significant digits), as YAML: what manifest.yaml records.
std::string resolved_yaml(const TuneSpec& spec);

}  // namespace quadsim::tune
