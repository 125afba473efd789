// The quadsim subcommands. Each add_*_options registers its options on the
// subcommand main.cpp made for it and returns what to run when it is parsed.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <string>

#include "quadsim/io/metrics_format.hpp"

namespace quadsim::cli {

// SPEC §8, including kRunsMissing, `collect`'s own code.
enum ExitCode : int {
  kSuccess = 0,
  kCheckFailed = 1,
  kUsageError = 2,
  kDiverged = 3,
  kIoError = 4,
  kRunsMissing = 5,  // `collect` wrote a table without some runs (missing, failed or unreadable)
  kInterrupted = 130,
};

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_run_options(CLI::App& command);
Command add_validate_options(CLI::App& command);
Command add_metrics_options(CLI::App& command);
Command add_check_options(CLI::App& command);
Command add_sweep_options(CLI::App& command);    // sweep_command.cpp
Command add_collect_options(CLI::App& command);  // sweep_command.cpp
Command add_tune_options(CLI::App& command);     // tune_options.cpp (SPEC §14)

/// `quadsim tune`'s arguments and what runs them: tune_command.cpp in
/// quadsim-tune, tune_forward.cpp (hands them to quadsim-tune) in quadsim.
struct TuneArguments {
  std::string tune_file;
  std::string output;
  unsigned jobs = 0;
  unsigned lanes = 0;  // 0: the widest this CPU runs
  bool resume = false;
  bool quiet = false;
};
int run_tune(const TuneArguments& args);

/// The options `sweep` and `tune` share (sweep_command.cpp): -o, their folder;
/// -j, batches at once; --lanes N, runs per batch, checked against what this
/// CPU runs (a usage error otherwise).
void add_batch_options(CLI::App& command, const std::string& folder_help, std::string& output,
                       unsigned& jobs, unsigned& lanes);

/// SIGINT and SIGTERM only set a flag that the simulation loops poll
/// (RunOptions::should_stop), so a run ends through its normal path and its
/// writer removes the temporary file (exit 130).
void install_stop_handlers();
bool stop_requested();

/// A duration as m:ss, or h:mm:ss from an hour, for progress lines.
std::string clock_time(double seconds);

/// "quadsim: error: <message>" on stderr.
void print_error(const std::string& message);

/// --format table|csv|json, shared by the commands that print tables.
void add_format_option(CLI::App& command, io::TableFormat& format);

}  // namespace quadsim::cli
