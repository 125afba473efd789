// `quadsim collect`: one aggregate table from several places.
//
// Sweep folders (they hold manifest.yaml, e.g. the shards of a Slurm array):
// their summary.csv rows are merged, sorted by run, into the same table that the
// whole sweep run in one place gives; runs no folder has are reported missing.
//
// Folders of result files (no manifest, e.g. from a shell loop of `quadsim run`)
// and result files themselves: each file is a row, in path order; `run` is its
// position, `hash` its scenario hash, and the parameter columns are the scenario
// keys whose values differ between the files (six disturbance channels that
// always agree are one `disturbance.all...` column). A file that does not read
// (corrupt, truncated, not a quadsim result) is a missing run, with a note
// saying why.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "quadsim/sweep/summary.hpp"

namespace quadsim::sweep {

struct Collection {
  SummaryTable table;
  std::size_t runs_total = 0;
  std::vector<std::size_t> missing;  // runs no folder has, or whose file does not read
  std::vector<std::size_t> failed;   // rows with status "error"
  std::vector<std::string> notes;    // e.g. a shard folder without summary.csv yet
};

/// Throws io::ScenarioError when the places do not belong together (two sweeps,
/// conflicting rows, sweep folders mixed with result files), io::ResultFileError
/// when one cannot be read.
Collection collect(const std::vector<std::filesystem::path>& places);

/// Run numbers as ranges: "3-7, 12, 40-49".
std::string describe_runs(const std::vector<std::size_t>& runs);

}  // namespace quadsim::sweep
