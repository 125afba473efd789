// `quadsim sweep` and `quadsim collect` (docs/sweeps.md).
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadsim/sweep/collect.hpp"
#include "quadsim/sweep/runner.hpp"
#include "quadsim/sweep/statistics.hpp"
#include "quadsim/sweep/summary.hpp"

namespace quadsim::cli {

std::string clock_time(double seconds) {
  const auto total = static_cast<long long>(seconds + 0.5);
  if (total >= 3600)
    return fmt::format("{}:{:02}:{:02}", total / 3600, total / 60 % 60, total % 60);
  return fmt::format("{}:{:02}", total / 60, total % 60);
}

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Runs per second over the runs actually run (kept ones cost nothing).
double run_rate(const sweep::SweepProgress& progress) {
  const std::size_t ran = progress.done - progress.reused;
  return progress.elapsed_s > 0.0 ? static_cast<double>(ran) / progress.elapsed_s : 0.0;
}

std::string eta_text(const sweep::SweepProgress& progress) {
  const double rate = run_rate(progress);
  if (rate <= 0.0) return "ETA --:--";
  return "ETA " + clock_time(static_cast<double>(progress.total - progress.done) / rate);
}

/// Progress on stderr: a bar redrawn in place on a terminal, else one plain line
/// per tenth of the runs (and at least once a minute), for logs.
class ProgressDisplay {
 public:
  ProgressDisplay(bool terminal, bool quiet) : terminal_(terminal), quiet_(quiet) {}

  void update(const sweep::SweepProgress& progress) {
    if (quiet_ || progress.total == 0) return;
    const Clock::time_point now = Clock::now();
    if (terminal_) {
      if (now - last_drawn_ < std::chrono::milliseconds(100) && progress.done < progress.total) {
        return;
      }
      constexpr std::size_t kWidth = 30;
      const std::size_t filled = kWidth * progress.done / progress.total;
      fmt::print(stderr, "\r\033[K[{:#<{}}{:.<{}}] {}/{} runs | {} failed | {:.2f} runs/s | {}", "",
                 filled, "", kWidth - filled, progress.done, progress.total, progress.failed(),
                 run_rate(progress), eta_text(progress));
      drawn_ = true;
    } else {
      const std::size_t tenth = 10 * progress.done / progress.total;
      if (tenth <= last_tenth_ && now - last_drawn_ < std::chrono::minutes(1)) return;
      last_tenth_ = tenth;
      fmt::print(stderr, "quadsim: sweep: {}/{} runs ({}%), {} failed, {:.2f} runs/s, {}\n",
                 progress.done, progress.total, 100 * progress.done / progress.total,
                 progress.failed(), run_rate(progress), eta_text(progress));
    }
    std::fflush(stderr);
    last_drawn_ = now;
  }

  /// Ends the bar's line.
  void close() {
    if (drawn_) fmt::print(stderr, "\n");
    drawn_ = false;
  }

 private:
  bool terminal_;
  bool quiet_;
  bool drawn_ = false;
  std::size_t last_tenth_ = 0;
  Clock::time_point last_drawn_{};
};

/// How the runs ran: "8 batches of up to 8 lanes on avx512", or "no batches, 3
/// runs alone" (--lanes 1).
std::string batching_text(const sweep::SweepOutcome& outcome) {
  const std::size_t lanes = lanes_of(outcome.path);
  if (lanes == 1) return fmt::format("no batches, {} runs alone", outcome.runs_alone);
  return fmt::format("{} batches of up to {} lanes on {}", outcome.batches, lanes,
                     name_of(outcome.path));
}

struct SweepArguments {
  std::string sweep_file;
  std::string output;
  unsigned jobs = 0;
  unsigned lanes = 0;
  std::string shard = "0/1";
  bool resume = false;
  bool metrics_only = false;
  bool quiet = false;
};

int run_sweep_command(const SweepArguments& args) {
  sweep::SweepOptions options;
  options.sweep_file = args.sweep_file;
  options.output_dir = args.output;
  options.jobs = args.jobs;
  options.lanes = args.lanes;
  options.shard = sweep::parse_shard(args.shard);
  options.resume = args.resume;
  options.metrics_only = args.metrics_only;
  options.should_stop = stop_requested;
  // Each run ends within a few thousand steps and removes its temporary file; a
  // repeated signal changes nothing (`timeout` and schedulers signal the group).
  install_stop_handlers();

  ProgressDisplay display(::isatty(STDERR_FILENO) == 1, args.quiet);
  const sweep::SweepOutcome outcome = sweep::run_sweep(
      options, [&display](const sweep::SweepProgress& progress) { display.update(progress); });
  display.close();

  const sweep::SweepProgress& progress = outcome.progress;
  if (outcome.interrupted) {
    fmt::print(stderr,
               "quadsim: interrupted: {} of {} runs finished, no summary written; the same "
               "command with --resume runs the rest\n",
               progress.done, progress.total);
    return kInterrupted;
  }
  for (const std::string& detail : outcome.rerun_details) {
    fmt::print(stderr, "quadsim: sweep --resume: {}\n", detail);
  }
  for (const std::string& detail : outcome.error_details) print_error(detail);
  if (!args.quiet || progress.errors > 0) {
    const std::size_t completed = progress.done - progress.diverged - progress.errors;
    fmt::print(stderr,
               "quadsim: sweep: {} runs{} in {:.1f} s ({:.2f} runs/s, -j {}, {}): {} completed, {} "
               "diverged, {} errors, {} kept from before\n",
               progress.total,
               options.shard.count > 1
                   ? fmt::format(" (shard {} of {} runs)", options.shard.text(), outcome.runs_total)
                   : std::string(),
               progress.elapsed_s, run_rate(progress), outcome.jobs, batching_text(outcome),
               completed, progress.diverged,
               progress.errors, progress.reused);
    fmt::print(stderr, "quadsim: wrote {0}/summary.csv, {0}/summary.h5 and {0}/manifest.yaml\n",
               outcome.output_dir.string());
    if (!outcome.statistics_files.empty()) {
      fmt::print(
          stderr, "quadsim: wrote {}/{}\n", outcome.output_dir.string(),
          fmt::join(outcome.statistics_files, fmt::format(", {}/", outcome.output_dir.string())));
    }
  }
  return progress.errors > 0 ? kIoError : kSuccess;
}

struct CollectArguments {
  std::vector<std::string> places;
  std::string output;
  std::string statistics;  // the aggregate statistics table, .csv or .h5
  std::string paired;      // the key of the paired comparison
  std::string paired_output;
};

/// --statistics and --paired: the tables of statistics.hpp from the collected rows.
void write_collected_statistics(const CollectArguments& args, const sweep::SummaryTable& table) {
  if (!args.paired.empty()) {
    // Before anything is written: a bad key is a usage error.
    const sweep::PairedTable paired = sweep::paired_comparison(table, args.paired);
    sweep::write_paired(args.paired_output, paired);
    fmt::print(stderr, "quadsim: collect: paired comparison along {} (baseline {}) into {}\n",
               paired.key, paired.baseline, args.paired_output);
  }
  if (!args.statistics.empty()) {
    sweep::write_statistics(args.statistics, sweep::aggregate_statistics(table));
    fmt::print(stderr, "quadsim: collect: statistics into {}\n", args.statistics);
  }
}

int run_collect_command(const CollectArguments& args) {
  const std::vector<fs::path> places(args.places.begin(), args.places.end());
  const sweep::Collection collection = sweep::collect(places);
  for (const std::string& note : collection.notes) fmt::print(stderr, "quadsim: {}\n", note);

  write_collected_statistics(args, collection.table);
  if (args.output.empty()) {
    fmt::print("{}", sweep::summary_csv(collection.table));
    std::fflush(stdout);
  } else if (fs::path(args.output).extension() == ".h5") {
    sweep::write_summary_h5(args.output, collection.table);
  } else {
    sweep::write_file_atomically(args.output, sweep::summary_csv(collection.table));
  }
  const std::string destination = args.output.empty() ? "stdout" : args.output;
  fmt::print(stderr, "quadsim: collect: {} of {} runs into {}\n", collection.table.rows.size(),
             collection.runs_total, destination);
  if (!collection.missing.empty()) {
    fmt::print(stderr, "quadsim: missing {} of {} runs: {}\n", collection.missing.size(),
               collection.runs_total, sweep::describe_runs(collection.missing));
  }
  if (!collection.failed.empty()) {
    fmt::print(stderr, "quadsim: {} runs have status error (no result): {}\n",
               collection.failed.size(), sweep::describe_runs(collection.failed));
  }
  return collection.missing.empty() && collection.failed.empty() ? kSuccess : kRunsMissing;
}

}  // namespace

void add_batch_options(CLI::App& command, const std::string& folder_help, std::string& output,
                       unsigned& jobs, unsigned& lanes) {
  command.add_option("-o,--output", output, folder_help);
  command
      .add_option("-j,--jobs", jobs,
                  "Batches (or runs alone) at once (default: the CPUs available)")
      ->check(CLI::PositiveNumber);
  const auto runs_here = [](std::string& text) -> std::string {
    unsigned count = 0;
    if (!CLI::detail::lexical_cast(text, count) || count == 0) {
      return fmt::format("{} lanes: this CPU runs {}", text, sweep::lane_counts_here());
    }
    try {
      static_cast<void>(sweep::lane_path_for(count));
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return {};
  };
  command
      .add_option("--lanes", lanes,
                  fmt::format("Runs of one structure per batch, in lockstep: 1 (no batches), 2, "
                              "4 or 8 (default: {}, the widest this CPU runs)",
                              lanes_of(widest_lane_path())))
      ->check(CLI::Validator(runs_here, ""));
}

Command add_sweep_options(CLI::App& sweep) {
  auto args = std::make_shared<SweepArguments>();
  sweep.add_option("sweep", args->sweep_file, "Sweep YAML file")->required();
  add_batch_options(sweep, "Sweep folder (default: results/<sweep file name>)", args->output,
                    args->jobs, args->lanes);
  sweep.add_option("--shard", args->shard,
                   "Run only shard K of N (runs r with r mod N = K), e.g. "
                   "--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT");
  sweep.add_flag("--resume", args->resume,
                 "Keep the runs already in the folder (completed or diverged); run the rest");
  sweep.add_flag("--metrics-only", args->metrics_only, "Write no /trajectory in the run files");
  sweep.add_flag("-q,--quiet", args->quiet, "No progress and no summary line on success");
  return {&sweep, [args] { return run_sweep_command(*args); }};
}

Command add_collect_options(CLI::App& collect) {
  auto args = std::make_shared<CollectArguments>();
  collect.add_option("places", args->places, "Sweep folders, or result files and their folders")
      ->required();
  collect.add_option("-o,--output", args->output,
                     "Table to write: .csv (default: CSV on stdout) or .h5 (compound dataset)");
  collect.add_option("--statistics", args->statistics,
                     "Also write the statistics over seeds per group of the other swept keys "
                     "(n, mean, sd, min, max, 95 % CI): .csv or .h5");
  CLI::Option* paired = collect.add_option(
      "--paired", args->paired,
      "Also compare along KEY, per seed, each value against the first (baseline): mean "
      "difference and its 95 % CI");
  CLI::Option* paired_output = collect.add_option(
      "--paired-output", args->paired_output, "Where --paired writes its table: .csv or .h5");
  paired->needs(paired_output);
  paired_output->needs(paired);
  return {&collect, [args] { return run_collect_command(*args); }};
}

}  // namespace quadsim::cli
