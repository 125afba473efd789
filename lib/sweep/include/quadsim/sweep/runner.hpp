// Running a sweep: every run of a shard, on a pool of threads, each
// into its own result file DIR/runs/<run>-<hash>.h5 (written atomically by
// io::ResultWriter), then DIR/summary.csv and DIR/summary.h5. Metrics-only runs
// hand their results to one more thread that writes the files, so that the
// compute threads never wait for the file system.
//
// Order of work: (1) every run of the shard is resolved through
// io::load_scenario_string with its overrides, so a bad value stops the sweep
// before anything is written (io::ScenarioError naming the sweep file's line);
// (2) DIR/manifest.yaml; (3) the runs; (4) the summary (and, unsharded, the
// statistics of statistics.hpp), only when no run was interrupted. Results do not depend on the number of threads: every run is a
// deterministic function of its scenario and the rows are ordered by run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/sweep/plan.hpp"

namespace quadsim::sweep {

struct SweepOptions {
  std::filesystem::path sweep_file;
  std::filesystem::path output_dir;  // empty: results/<sweep file stem>
  unsigned jobs = 0;                 // 0: available_cpus()
  Shard shard;
  /// Keep every result file that reads back as completed or diverged; run the
  /// rest (missing, unreadable, truncated or corrupt files, the last three
  /// reported in SweepOutcome::rerun_details).
  bool resume = false;
  bool metrics_only = false;  // no /trajectory in the run files
  /// Polled between runs and inside them; true stops the sweep (SIGINT). May be null.
  bool (*should_stop)() = nullptr;
};

struct SweepProgress {
  std::size_t total = 0;   // runs of this shard
  std::size_t done = 0;    // finished, including reused ones
  std::size_t reused = 0;  // kept from an earlier sweep by --resume
  std::size_t diverged = 0;
  std::size_t errors = 0;  // runs that produced no result
  double elapsed_s = 0.0;  // since the first run started
  [[nodiscard]] std::size_t failed() const { return diverged + errors; }
};

struct SweepOutcome {
  std::filesystem::path output_dir;
  std::size_t runs_total = 0;  // the whole sweep
  unsigned jobs = 1;
  SweepProgress progress;
  bool interrupted = false;                // no summary was written
  std::vector<std::string> error_details;  // "run N: why", for status "error"
  std::vector<std::string> statistics_files;  // written beside the summary (statistics.hpp)
  /// "run N: why; ran it again", for files --resume found but could not keep
  /// (corrupt, truncated, foreign).
  std::vector<std::string> rerun_details;
};

using ProgressCallback = std::function<void(const SweepProgress&)>;

/// Runs the sweep. `on_progress` is called on the calling thread a few times a
/// second and after the last run. Throws io::ScenarioError for a bad sweep file,
/// a run that does not resolve or a folder that holds another sweep (nothing is
/// written then), io::ResultFileError when the folder cannot be written.
SweepOutcome run_sweep(const SweepOptions& options, const ProgressCallback& on_progress);

/// One run of run_scenarios: completed, diverged or (stopped) interrupted, and
/// its metric tables (SPEC §7).
struct ScenarioRun {
  RunStatus status = RunStatus::interrupted;
  std::string status_detail;
  MetricTables metrics;
};

/// Runs already resolved scenarios, metrics only, on `jobs` threads (0:
/// available_cpus()), as a sweep runs its runs, and writes nothing: for callers
/// that hand the runner batches of runs themselves (`quadsim tune`). Results are
/// in the order of `scenarios` and do not depend on `jobs`. `should_stop` (may
/// be null) is polled between runs and inside them; the runs it stops, and
/// those not started, are `interrupted`.
std::vector<ScenarioRun> run_scenarios(std::span<const Scenario> scenarios, unsigned jobs,
                                       bool (*should_stop)());

/// CPUs this process may run on (its affinity mask, as Slurm and taskset set it).
unsigned available_cpus();

/// The result file of a run inside the sweep folder: runs/<run>-<hash>.h5, the
/// run zero-padded to the width of the sweep's largest run number (at least 6).
std::filesystem::path run_file(std::size_t run, std::size_t runs_total, std::uint64_t hash);

}  // namespace quadsim::sweep
