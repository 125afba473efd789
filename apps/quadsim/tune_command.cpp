// `quadsim tune` (SPEC §14): gains found by search. Linked into quadsim-tune
// only, which links pagmo2 (tune_forward.cpp says why).
#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "commands.hpp"
#include "quadsim/tune/tune.hpp"

namespace quadsim::cli {

namespace {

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

}  // namespace

int run_tune(const TuneArguments& args) {
  tune::TuneOptions options;
  options.tune_file = args.tune_file;
  options.output_dir = args.output;
  options.jobs = args.jobs;
  options.lanes = args.lanes;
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

}  // namespace quadsim::cli
