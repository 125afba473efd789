// quadsim: batch runner for the BSMC + super-twisting observer closed loop.
//
//   quadsim SCENARIO.yaml [options]        run one scenario (same as `quadsim run`)
//   quadsim validate SCENARIO.yaml         parse and check only
//   quadsim metrics RESULT.h5              print the stored metric tables
//   quadsim check RESULT.h5 GOLDEN.csv     compare metrics with a golden table
//   quadsim sweep SWEEP.yaml               run a parameter sweep into one table
//   quadsim collect DIR...                 merge sweep shards into one table
//   quadsim tune TUNE.yaml                 search gains with pagmo2 (SPEC §14)
//
// Exit codes (SPEC §8): 0 success, 1 check found a difference, 2 usage or
// configuration error, 3 diverged, 4 I/O error, 130 interrupted.
#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace {

using namespace quadsim::cli;

struct Subcommand {
  const char* name;
  const char* description;
  Command (*add_options)(CLI::App&);
};

const std::array<Subcommand, 7> kSubcommands = {{
    {"run", "Run one scenario, print its metric tables and write an HDF5 result", add_run_options},
    {"validate", "Parse and check a scenario; run nothing", add_validate_options},
    {"metrics", "Print the metric tables of a result", add_metrics_options},
    {"check", "Compare a result's metrics with a golden CSV table; exit 1 on any difference",
     add_check_options},
    {"sweep",
     "Run every scenario of a sweep file (grid, zip, random) into DIR/runs/, with one "
     "aggregate table DIR/summary.csv and DIR/summary.h5",
     add_sweep_options},
    {"collect",
     "Merge sweep folders (shards) into one table sorted by run, or tabulate folders of "
     "result files; exit 5 when runs are missing or failed",
     add_collect_options},
    {"tune",
     "Search numeric scenario keys within bounds for the values that minimise or maximise a "
     "metric, or trade two off (a Pareto front), with pagmo2; exit 3 when nothing was feasible",
     add_tune_options},
}};

int main_checked(int argc, char** argv) {
  CLI::App app{"quadsim: batch experiments with a backstepping sliding-mode controller and a "
               "super-twisting disturbance observer for a quadrotor.\n"
               "Usage: quadsim SCENARIO.yaml [options]   (same as `quadsim run`)\n"
               "Exit codes: 0 ok, 1 check found differences, 2 usage/configuration error, "
               "3 diverged, 4 I/O error, 130 interrupted."};
  app.set_version_flag("--version", fmt::format("quadsim {}", QUADSIM_VERSION));
  app.require_subcommand(1);

  // `quadsim SCENARIO.yaml ...` is `quadsim run SCENARIO.yaml ...`.
  std::vector<std::string> words(argv + 1, argv + argc);
  const auto is_subcommand = [&](const std::string& word) {
    for (const Subcommand& subcommand : kSubcommands) {
      if (word == subcommand.name) return true;
    }
    return false;
  };
  if (!words.empty() && !is_subcommand(words.front()) && words.front().rfind('-', 0) != 0) {
    words.insert(words.begin(), "run");
  }
  // Only the subcommand named first gets its options, the others are listed
  // for --help (their options cost ~0.2 M instructions of start-up a run); with
  // no subcommand first (--help, --version) every one gets them.
  const bool named = !words.empty() && is_subcommand(words.front());
  std::vector<Command> commands;
  for (const Subcommand& subcommand : kSubcommands) {
    CLI::App* command = app.add_subcommand(subcommand.name, subcommand.description);
    if (!named || words.front() == subcommand.name) {
      commands.push_back(subcommand.add_options(*command));
    }
  }
  std::vector<const char*> cli_argv{argv[0]};
  for (const std::string& word : words) cli_argv.push_back(word.c_str());
  try {
    app.parse(static_cast<int>(cli_argv.size()), cli_argv.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kSuccess : kUsageError;
  }

  for (const Command& command : commands) {
    if (command.app->parsed()) return command.run();
  }
  return kUsageError;
}

int main_reporting_errors(int argc, char** argv) {
  try {
    return main_checked(argc, argv);
  } catch (const quadsim::io::ScenarioError& e) {
    print_error(e.what());
    return kUsageError;
  } catch (const quadsim::io::ResultFileError& e) {
    print_error(e.what());
    return kIoError;
  } catch (const std::exception& e) {
    print_error(e.what());
    return kIoError;
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int code = main_reporting_errors(argc, argv);
#if defined(__SANITIZE_ADDRESS__)
  return code;  // LeakSanitizer checks at exit
#else
  // Every file is closed and every thread joined by now: skip the exit handlers,
  // which only free memory (HDF5's H5close, ~1 M instructions of a short run).
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
#endif
}
