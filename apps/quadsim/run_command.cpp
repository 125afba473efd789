// `quadsim run` and `quadsim validate`.
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::cli {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void request_stop(int) { g_stop_requested = 1; }
bool stop_requested() { return g_stop_requested != 0; }

/// SIGINT and SIGTERM only set a flag that the loop polls, so the run ends
/// through the normal path and the writer removes its temporary file.
void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

struct RunArguments {
  std::string scenario;
  std::string output;
  std::vector<std::string> sets;
  int every = 0;  // 0: as the scenario says
  bool no_trajectory = false;
  io::TableFormat format = io::TableFormat::table;
  bool quiet = false;
};

std::vector<io::Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<io::Override> overrides;
  for (const std::string& text : sets) overrides.push_back(io::parse_override(text));
  return overrides;
}

/// `--set` texts and the run's own flags as overrides, so that they pass the
/// same checks as the file and end up in the resolved scenario.
std::vector<io::Override> collect_overrides(const RunArguments& args) {
  std::vector<io::Override> overrides = parse_overrides(args.sets);
  if (args.every != 0) overrides.push_back({"output.every", std::to_string(args.every)});
  if (args.no_trajectory) overrides.push_back({"output.trajectory", "false"});
  if (!args.output.empty()) {
    // Single-quoted so that the path stays a string whatever it looks like.
    std::string quoted = "'";
    for (char c : args.output) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    overrides.push_back({"output.file", quoted + "'"});
  }
  return overrides;
}

void print_warnings(const Scenario& scenario) {
  for (const std::string& warning : gain_warnings(scenario)) {
    fmt::print(stderr, "quadsim: warning: {}\n", warning);
  }
}

int run_scenario(const RunArguments& args) {
  const Scenario scenario = io::load_scenario_file(args.scenario, collect_overrides(args));
  if (!args.quiet) print_warnings(scenario);

  const fs::path output = scenario.output_file();
  std::error_code ec;
  if (fs::equivalent(output, args.scenario, ec)) {
    print_error(fmt::format("the output file '{}' is the scenario itself", output.string()));
    return kUsageError;
  }
  // The default results/ folder is created on demand; an explicit folder must exist.
  if (scenario.output.file.empty() && output.has_parent_path()) {
    fs::create_directories(output.parent_path(), ec);
  }

  io::ResultWriter writer(output, scenario, io::to_yaml(scenario), scenario.output.trajectory);
  install_stop_handlers();
  RunOptions options;
  options.every = scenario.output.every;
  options.record = scenario.output.trajectory;
  options.should_stop = stop_requested;
  const RunResult result = simulate(scenario, options, &writer);

  if (result.status == RunStatus::interrupted) {
    // The writer's destructor removes its temporary file; an older result stays.
    fmt::print(stderr, "quadsim: {}; nothing written\n", result.status_detail);
    return kInterrupted;
  }
  writer.finish(result);

  if (!args.quiet) {
    fmt::print("{}", io::format_metrics(result.metrics, args.format));
    std::fflush(stdout);
  }
  if (result.status == RunStatus::diverged) {
    fmt::print(stderr, "quadsim: {}\nquadsim: wrote what it had to {}\n", result.status_detail,
               output.string());
    return kDiverged;
  }
  if (!args.quiet) fmt::print(stderr, "quadsim: wrote {}\n", output.string());
  return kSuccess;
}

}  // namespace

void print_error(const std::string& message) {
  fmt::print(stderr, "quadsim: error: {}\n", message);
}

void add_format_option(CLI::App& command, io::TableFormat& format) {
  static const std::map<std::string, io::TableFormat> kChoices = {
      {"table", io::TableFormat::table},
      {"csv", io::TableFormat::csv},
      {"json", io::TableFormat::json}};
  command.add_option("--format", format, "Table format: table, csv or json")
      ->transform(CLI::CheckedTransformer(kChoices, CLI::ignore_case));
}

Command add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArguments>();
  CLI::App* run = app.add_subcommand(
      "run", "Run one scenario, print its metric tables and write an HDF5 result");
  run->add_option("scenario", args->scenario, "Scenario YAML file")->required();
  run->add_option("-o,--output", args->output,
                  "Result file (default: output.file, or results/<name>.h5)");
  run->add_option("--set", args->sets,
                  "Override a key: --set controller.k1=0.8 (repeatable; the value is YAML)")
      ->take_all();
  run->add_option("--every", args->every, "Store every Nth step in /trajectory")
      ->check(CLI::PositiveNumber);
  run->add_flag("--no-trajectory", args->no_trajectory, "Write metrics only, no /trajectory");
  add_format_option(*run, args->format);
  run->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {run, [args] { return run_scenario(*args); }};
}

Command add_validate_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* validate_cmd = app.add_subcommand("validate", "Parse and check a scenario; run nothing");
  validate_cmd->add_option("scenario", *path, "Scenario YAML file")->required();
  validate_cmd->add_option("--set", *sets, "Override a key, as for run")->take_all();
  return {validate_cmd, [path, sets] {
            const Scenario scenario = io::load_scenario_file(*path, parse_overrides(*sets));
            print_warnings(scenario);
            fmt::print("{}: ok ({} steps of {} s with {}, output {})\n", *path, scenario.steps(),
                       scenario.simulation.dt,
                       name_of(kIntegratorNames, scenario.simulation.integrator),
                       scenario.output_file());
            return static_cast<int>(kSuccess);
          }};
}

}  // namespace quadsim::cli
