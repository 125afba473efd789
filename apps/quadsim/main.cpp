// quadsim: batch runner for the BSMC + super-twisting observer closed loop.
//
//   quadsim SCENARIO.yaml [options]        run one scenario (same as `quadsim run`)
//   quadsim validate SCENARIO.yaml         parse and check only
//   quadsim metrics RESULT.h5              print the stored metric tables
//   quadsim check RESULT.h5 GOLDEN.csv     compare metrics with a golden table
//
// Exit codes (SPEC §8): 0 success, 1 check found a difference, 2 usage or
// configuration error, 3 diverged, 4 I/O error, 130 interrupted.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "quadsim/core/simulation.hpp"
#include "quadsim/io/golden.hpp"
#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace {

namespace fs = std::filesystem;
using namespace quadsim;

enum ExitCode : int {
  kSuccess = 0,
  kCheckFailed = 1,
  kUsageError = 2,
  kDiverged = 3,
  kIoError = 4,
  kInterrupted = 130,
};

volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void request_stop(int) { g_stop_requested = 1; }
bool stop_requested() { return g_stop_requested != 0; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void print_error(const std::string& message) { fmt::print(stderr, "quadsim: error: {}\n", message); }

const std::map<std::string, io::TableFormat> kFormatChoices = {
    {"table", io::TableFormat::table}, {"csv", io::TableFormat::csv}, {"json", io::TableFormat::json}};

struct RunArguments {
  std::string scenario;
  std::string output;
  std::vector<std::string> sets;
  int every = 0;  // 0: as the scenario says
  bool no_trajectory = false;
  io::TableFormat format = io::TableFormat::table;
  bool quiet = false;
};

/// `--set` texts and the run's own flags as overrides, so that they pass the
/// same checks as the file and end up in the resolved scenario.
std::vector<io::Override> collect_overrides(const RunArguments& args) {
  std::vector<io::Override> overrides;
  for (const std::string& text : args.sets) overrides.push_back(io::parse_override(text));
  if (args.every != 0) overrides.push_back({"output.every", std::to_string(args.every)});
  if (args.no_trajectory) overrides.push_back({"output.trajectory", "false"});
  if (!args.output.empty()) {
    // Quoted so that the path stays a string whatever it looks like.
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
  const std::vector<io::Override> overrides = collect_overrides(args);
  const Scenario scenario = io::load_scenario_file(args.scenario, overrides);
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

int validate_scenario(const std::string& path, const std::vector<std::string>& sets) {
  std::vector<io::Override> overrides;
  for (const std::string& text : sets) overrides.push_back(io::parse_override(text));
  const Scenario scenario = io::load_scenario_file(path, overrides);
  print_warnings(scenario);
  fmt::print("{}: ok ({} steps of {} s with {}, output {})\n", path, scenario.steps(),
             scenario.simulation.dt, name_of(kIntegratorNames, scenario.simulation.integrator),
             scenario.output_file());
  return kSuccess;
}

int print_stored_metrics(const std::string& path, io::TableFormat format) {
  const io::StoredResult stored = io::read_result(path);
  fmt::print("{}", io::format_metrics(stored.metrics, format));
  if (stored.status != "completed") {
    fmt::print(stderr, "quadsim: {} is a {} run: {}\n", path, stored.status, stored.status_detail);
  }
  return kSuccess;
}

int check_result(const std::string& result_path, const std::string& golden_path,
                 const io::Tolerance& tolerance) {
  const io::StoredResult stored = io::read_result(result_path);
  std::vector<io::MetricRow> golden;
  try {
    golden = io::read_metric_csv(golden_path);
  } catch (const std::runtime_error& e) {
    print_error(e.what());
    return kIoError;
  }
  const auto differences = io::compare_metrics(golden, io::metric_rows(stored.metrics), tolerance);
  if (stored.status != "completed") {
    fmt::print("{}: status {} ({})\n", result_path, stored.status, stored.status_detail);
  }
  if (differences.empty() && stored.status == "completed") {
    fmt::print("{}: all {} metrics match {}\n", result_path, golden.size(), golden_path);
    return kSuccess;
  }
  fmt::print("{}", io::format_differences(differences));
  fmt::print("{}: {} of {} metrics differ from {}\n", result_path, differences.size(),
             golden.size(), golden_path);
  return kCheckFailed;
}

bool is_subcommand(const std::string& word) {
  return word == "run" || word == "validate" || word == "metrics" || word == "check";
}

int main_checked(int argc, char** argv) {
  // `quadsim SCENARIO.yaml ...` is `quadsim run SCENARIO.yaml ...`.
  std::vector<std::string> words(argv + 1, argv + argc);
  if (!words.empty() && !is_subcommand(words.front()) && words.front().rfind('-', 0) != 0) {
    words.insert(words.begin(), "run");
  }

  CLI::App app{"quadsim: batch experiments with a backstepping sliding-mode controller and a "
               "super-twisting disturbance observer for a quadrotor.\n"
               "Usage: quadsim SCENARIO.yaml [options]   (same as `quadsim run`)\n"
               "Exit codes: 0 ok, 1 check found differences, 2 usage/configuration error, "
               "3 diverged, 4 I/O error, 130 interrupted."};
  app.set_version_flag("--version", fmt::format("quadsim {}", QUADSIM_VERSION));
  app.require_subcommand(1);

  RunArguments run_args;
  CLI::App* run = app.add_subcommand("run", "Run one scenario, print its metric tables and write "
                                            "an HDF5 result");
  run->add_option("scenario", run_args.scenario, "Scenario YAML file")->required();
  run->add_option("-o,--output", run_args.output, "Result file (default: output.file, or "
                                                  "results/<name>.h5)");
  run->add_option("--set", run_args.sets, "Override a key: --set controller.k1=0.8 (repeatable; "
                                          "the value is YAML)")
      ->take_all();
  run->add_option("--every", run_args.every, "Store every Nth step in /trajectory")
      ->check(CLI::PositiveNumber);
  run->add_flag("--no-trajectory", run_args.no_trajectory, "Write metrics only, no /trajectory");
  run->add_option("--format", run_args.format, "Table format: table, csv or json")
      ->transform(CLI::CheckedTransformer(kFormatChoices, CLI::ignore_case));
  run->add_flag("-q,--quiet", run_args.quiet, "Print nothing on success");

  std::string validate_path;
  std::vector<std::string> validate_sets;
  CLI::App* validate_cmd = app.add_subcommand("validate", "Parse and check a scenario; run nothing");
  validate_cmd->add_option("scenario", validate_path, "Scenario YAML file")->required();
  validate_cmd->add_option("--set", validate_sets, "Override a key, as for run")->take_all();

  std::string metrics_path;
  io::TableFormat metrics_format = io::TableFormat::table;
  CLI::App* metrics_cmd = app.add_subcommand("metrics", "Print the metric tables of a result");
  metrics_cmd->add_option("result", metrics_path, "HDF5 result file")->required();
  metrics_cmd->add_option("--format", metrics_format, "Table format: table, csv or json")
      ->transform(CLI::CheckedTransformer(kFormatChoices, CLI::ignore_case));

  std::string check_result_path, check_golden_path;
  io::Tolerance tolerance;
  double rtol = 0.0;
  CLI::App* check_cmd = app.add_subcommand(
      "check", "Compare a result's metrics with a golden CSV table; exit 1 on any difference");
  check_cmd->add_option("result", check_result_path, "HDF5 result file")->required();
  check_cmd->add_option("golden", check_golden_path, "Golden table (table,name,metric,value)")
      ->required();
  CLI::Option* rtol_option = check_cmd->add_option(
      "--rtol", rtol, "Relative tolerance for every metric (default: SPEC §6 per metric: "
                      "1e-4 integrals, 1e-6 FIT, 1e-2 total variation, 1e-3 max/final)");
  rtol_option->check(CLI::NonNegativeNumber);
  check_cmd->add_option("--atol", tolerance.atol, "Absolute tolerance (default 1e-12)")
      ->check(CLI::NonNegativeNumber);

  std::vector<const char*> cli_argv{argv[0]};
  for (const std::string& word : words) cli_argv.push_back(word.c_str());
  try {
    app.parse(static_cast<int>(cli_argv.size()), cli_argv.data());
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kSuccess : kUsageError;
  }
  if (rtol_option->count() > 0) tolerance.rtol = rtol;

  if (run->parsed()) return run_scenario(run_args);
  if (validate_cmd->parsed()) return validate_scenario(validate_path, validate_sets);
  if (metrics_cmd->parsed()) return print_stored_metrics(metrics_path, metrics_format);
  return check_result(check_result_path, check_golden_path, tolerance);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return main_checked(argc, argv);
  } catch (const io::ScenarioError& e) {
    print_error(e.what());
    return kUsageError;
  } catch (const io::ResultFileError& e) {
    print_error(e.what());
    return kIoError;
  } catch (const std::exception& e) {
    print_error(e.what());
    return kIoError;
  }
}
