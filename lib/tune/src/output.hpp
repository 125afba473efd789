// The files of a tuning folder (SPEC §14.3), private to quadsim_tune.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/tune/tune.hpp"

namespace quadsim::tune::detail {

inline constexpr std::string_view kFeasible = "feasible";
inline constexpr std::string_view kInfeasible = "infeasible";

/// generation, index, each parameter, status, diverged_seeds, each recorded
/// metric, rank.
std::vector<std::string> evaluation_columns(const TuneSpec& spec);

/// evaluations.csv: values with 17 significant digits.
std::string evaluations_csv(const TuneSpec& spec, const std::vector<Evaluation>& evaluations);

/// evaluations.h5: the same table as the compound dataset /evaluations.
void write_evaluations_h5(const std::filesystem::path& path, const TuneSpec& spec,
                          std::span<const Evaluation> evaluations);

/// Reads evaluations_csv() text back (rank is recomputed by the caller).
/// Throws io::ResultFileError naming `source_name` and the line.
std::vector<Evaluation> parse_evaluations_csv(std::string_view text, std::string_view source_name,
                                              const TuneSpec& spec);

/// pareto.csv: point, file, generation, index, each parameter, each recorded metric.
std::string pareto_csv(const TuneSpec& spec, const std::vector<Evaluation>& evaluations,
                       const std::vector<std::size_t>& front,
                       const std::vector<std::string>& files);

/// manifest.yaml of a tuning folder.
struct TuneManifest {
  std::string quadsim_version;
  std::string tune_file;
  std::string tune_hash;  // FNV-1a of resolved_yaml()
  std::string base_hash;  // FNV-1a of the base scenario's text
  std::string resolved;   // resolved_yaml()
  std::size_t evaluations = 0;
  unsigned last_generation = 0;  // the last generation written (0: the initial population)
  bool complete = false;
};

std::string manifest_yaml(const TuneManifest& manifest);

/// Throws io::ResultFileError when `path` is not a tuning manifest.
TuneManifest read_manifest(const std::filesystem::path& path);

}  // namespace quadsim::tune::detail
