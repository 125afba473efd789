// `quadsim tune` (SPEC §14): gains found by search.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "quadsim/tune/tune.hpp"

namespace quadsim::cli {

namespace {

struct TuneArguments {
  std::string tune_file;
  std::string output;
  unsigned jobs = 0;
  bool resume = false;
  bool quiet = false;
};

/// One line per generation on stderr: best so far (or the front's size),
/// feasible count, evaluations/s and ETA.
void print_generation(const tune::GenerationProgress& progress) {
  const std::string best =
      progress.best ? fmt::format("best {} {:.6g}", progress.objective, *progress.best)
      : progress.front > 0 ? fmt::format("front {} points", progress.front)
                           : std::string("nothing feasible yet");
  const std::string replayed =
      progress.replayed > 0 ? fmt::format(", {} replayed", progress.replayed) : std::string();
  fmt::print(stderr,
             "quadsim: tune: generation {}/{}: {} evaluations{}, {} feasible, {}, {:.2f} "
             "evaluations/s, ETA {}\n",
             progress.generation, progress.generations, progress.evaluations, replayed,
             progress.feasible, best, progress.evaluations_per_s,
             progress.evaluations_per_s > 0.0 ? clock_time(progress.eta_s) : "--:--");
  std::fflush(stderr);
}

int run_tune_command(const TuneArguments& args) {
  tune::TuneOptions options;
  options.tune_file = args.tune_file;
  options.output_dir = args.output;
  options.jobs = args.jobs;
  options.resume = args.resume;
  options.should_stop = stop_requested;
  install_stop_handlers();

  const tune::TuneOutcome outcome =
      tune::run_tune(options, [&args](const tune::GenerationProgress& progress) {
        if (!args.quiet) print_generation(progress);
      });
  if (outcome.interrupted) {
    fmt::print(stderr,
               "quadsim: interrupted: kept the {} evaluations of {} whole generations (the "
               "initial population counted) in {}; the same command with --resume continues\n",
               outcome.evaluations, outcome.generations_kept, outcome.output_dir.string());
    return kInterrupted;
  }
  if (!args.quiet || outcome.feasible == 0) {
    fmt::print(stderr, "quadsim: tune: {} evaluations (-j {}), {} feasible; wrote {}/{}\n",
               outcome.evaluations, outcome.jobs, outcome.feasible, outcome.output_dir.string(),
               fmt::join(outcome.files, fmt::format(", {}/", outcome.output_dir.string())));
  }
  if (outcome.feasible == 0) {
    print_error("no candidate was feasible: every one diverged or failed a constraint");
    return kDiverged;  // SPEC §14.4
  }
  return kSuccess;
}

}  // namespace

Command add_tune_options(CLI::App& tune) {
  auto args = std::make_shared<TuneArguments>();
  tune.add_option("tune", args->tune_file, "Tuning YAML file")->required();
  tune.add_option("-o,--output", args->output,
                  "Tuning folder (default: results/tune-<tuning file name>)");
  tune.add_option("-j,--jobs", args->jobs, "Runs at once (default: the CPUs available)")
      ->check(CLI::PositiveNumber);
  tune.add_flag("--resume", args->resume,
                "Continue an interrupted tune in the folder: its completed generations are "
                "replayed, not run again");
  tune.add_flag("-q,--quiet", args->quiet, "No progress lines and no summary line on success");
  return {&tune, [args] { return run_tune_command(*args); }};
}

}  // namespace quadsim::cli
