// The sweep file: a base scenario and the axes varied over it, each
// axis a dotted key as `--set` takes it (SPEC §10). Parsing is strict like the
// scenario loader's: unknown keys, wrong types and bad ranges are an
// io::ScenarioError that names file:line:col and the key path.
//
//   base: ../case2.yaml              # relative to the sweep file
//   set: {simulation.duration: 5.0}  # fixed overrides
//   grid:                            # Cartesian product, first axis slowest
//     controller.k1: [0.25, 0.5, 1.0]
//     disturbance.all.sines.0.amplitude: {linspace: [0.5, 3.0, 6]}
//     observer.filter_tau: {logspace: [0.01, 0.1, 3]}   # endpoint values, not exponents
//   zip: {controller.k2: [1, 2], observer.alpha: [8, 16]}  # varied together
//   random: {samples: 4, seed: 1, params: {observer.lambda: {uniform: [12, 20]}}}
//   seeds: 20                        # grid axis seed = 1..20 (SPEC §12.1), fastest of the grid
//   statistics: {paired: controller.switching}   # statistics.* and paired.* (statistics.hpp)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace quadsim::sweep {

/// One value an axis takes: YAML text as `--set KEY=VALUE` takes it, and the
/// place in the sweep file it came from ("file:line:col").
struct AxisValue {
  std::string text;
  std::string location;
};

/// A dotted scenario key and the values it takes.
struct Axis {
  std::string key;
  std::string location;  // where the key is written
  std::vector<AxisValue> values;
};

enum class Distribution { uniform, loguniform };

/// A parameter drawn per Monte Carlo sample from [low, high).
struct RandomParameter {
  std::string key;
  std::string location;
  Distribution distribution = Distribution::uniform;
  double low = 0.0;
  double high = 0.0;
};

struct RandomSpec {
  std::size_t samples = 0;  // 0: no Monte Carlo dimension
  std::uint64_t seed = 0;
  std::vector<RandomParameter> parameters;  // in file order, which is draw order
};

/// The scenario key of the random streams' seed (SPEC §12.1): what `seeds: N`
/// sweeps, and what the statistics average over.
inline constexpr std::string_view kSeedKey = "seed";

/// The `statistics` section: present means write the statistics tables; `paired`
/// names a grid axis to compare along (its first value is the baseline).
struct StatisticsSpec {
  bool requested = false;
  std::string paired;  // empty: no paired comparison
  std::string paired_location;
};

struct SweepSpec {
  std::string source_name;     // the sweep file as messages name it
  std::filesystem::path base;  // the base scenario, resolved against the sweep file
  std::vector<Axis> set;       // fixed overrides: one value each
  std::vector<Axis> grid;      // Cartesian product, in file order
  std::vector<Axis> zip;       // equal lengths, varied together
  RandomSpec random;
  StatisticsSpec statistics;
};

/// Reads and checks a sweep file; `base` is resolved against its folder and must
/// exist. Throws io::ScenarioError.
SweepSpec load_sweep_file(const std::filesystem::path& path);

/// The same from text; `base_directory` stands for the sweep file's folder.
SweepSpec parse_sweep(std::string_view yaml, std::string_view source_name,
                      const std::filesystem::path& base_directory);

/// `count` evenly spaced values from `first` to `last`, both exact.
std::vector<double> linspace(double first, double last, std::size_t count);

/// `count` values from `first` to `last` (both > 0, both exact) evenly spaced in
/// log: first (last/first)^(i/(count-1)). Takes values, like numpy.geomspace, not
/// exponents like numpy.logspace.
std::vector<double> logspace(double first, double last, std::size_t count);

}  // namespace quadsim::sweep
