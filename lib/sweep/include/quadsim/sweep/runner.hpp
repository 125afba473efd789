// Running a sweep: every run of a shard, on a pool of threads, each
// into its own result file DIR/runs/<run>-<hash>.h5 (written atomically by
// io::ResultWriter), then DIR/summary.csv and DIR/summary.h5. Runs hand their
// results to one more thread that writes (metrics only) or ends (with a
// trajectory) their files, so that the compute threads never wait for the file
// system.
//
// Order of work: (1) every run of the shard is resolved, its overrides on the
// base scenario parsed once (io::ScenarioSource), so a bad value stops the sweep
// before anything is written (io::ScenarioError naming the sweep file's line);
// (2) DIR/manifest.yaml; (3) the runs (with --resume, first the files it keeps,
// then the rest in batches); (4) the summary (and, unsharded, the
// statistics of statistics.hpp), only when no run was interrupted. Results do not depend on the number of threads: every run is a
// deterministic function of its scenario and the rows are ordered by run.
//
// Batches: the runs to run (after --resume kept its files) that share a
// batch_key run in lockstep, lanes_of(path) at a time, in run order within each
// key; with --lanes 1 every run runs alone through simulate(). A batch is one job
// of the pool. Lane k of a batch gives what simulate() gives for its run, bit
// for bit, so no file and no row depends on the lanes either.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "quadsim/core/batch.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/sweep/plan.hpp"

namespace quadsim::sweep {

struct SweepOptions {
  std::filesystem::path sweep_file;
  std::filesystem::path output_dir;  // empty: results/<sweep file stem>
  unsigned jobs = 0;                 // 0: available_cpus(); batches at once
  unsigned lanes = 0;                // runs per batch: 0 the widest the CPU runs (lane_path_for)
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
  LanePath path = LanePath::scalar;  // lanes_of(path): the most runs a batch holds
  std::size_t batches = 0;           // through simulate_batch, each of 1 to lanes_of(path) runs
  std::size_t runs_alone = 0;        // through simulate(): --lanes 1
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

struct ScenarioRunOptions {
  unsigned jobs = 0;   // 0: available_cpus(); batches at once
  unsigned lanes = 0;  // as SweepOptions::lanes
  /// Polled between runs and inside them; the runs it stops, and those not
  /// started, are `interrupted`. May be null.
  bool (*should_stop)() = nullptr;
};

/// Runs already resolved scenarios, metrics only, as a sweep runs its runs (in
/// batches, on a pool of threads), and writes nothing: for callers that hand
/// the runner groups of runs themselves (`quadsim tune`). Results are in the
/// order of `scenarios` and depend neither on `jobs` nor on `lanes`.
std::vector<ScenarioRun> run_scenarios(std::span<const Scenario> scenarios,
                                       const ScenarioRunOptions& options);

/// The lane path of `--lanes N`: N = 1, 2, 4 or 8 (1: no batches), 0 for the
/// widest this CPU runs. Throws std::invalid_argument, saying what this CPU
/// runs, for any other N or one wider than the CPU runs.
LanePath lane_path_for(unsigned lanes);

/// What this CPU runs, for messages: "1, 2, 4 or 8 lanes (scalar, sse2, avx2, avx512)".
std::string lane_counts_here();

/// The kind of a run for batch_runs: runs of one kind can share a batch;
/// kRunsAlone never does.
inline constexpr std::size_t kRunsAlone = static_cast<std::size_t>(-1);

/// The jobs of a pool: indices 0..kinds.size()-1 grouped into batches of at
/// most `lanes` indices of one kind, in increasing order within each kind; an
/// index of kind kRunsAlone is a job of its own. Jobs are ordered by their
/// first index, so the pool works through the runs in run order.
std::vector<std::vector<std::size_t>> batch_runs(std::span<const std::size_t> kinds,
                                                 std::size_t lanes);

/// CPUs this process may run on (io::available_cpus).
using io::available_cpus;

/// The result file of a run inside the sweep folder: runs/<run>-<hash>.h5, the
/// run zero-padded to the width of the sweep's largest run number (at least 6).
std::filesystem::path run_file(std::size_t run, std::size_t runs_total, std::uint64_t hash);

}  // namespace quadsim::sweep
