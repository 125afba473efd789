// `quadsim run` and `quadsim validate`.
#include <fmt/format.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "verify_step.hpp"

namespace quadsim::cli {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void request_stop(int) { g_stop_requested = 1; }

struct RunArguments {
  std::string scenario;
  std::string output;
  std::vector<std::string> sets;
  int every = 0;  // 0: as the scenario says
  bool no_trajectory = false;
  io::TableFormat format = io::TableFormat::table;
  bool quiet = false;
  bool verify_step = false;  // SPEC §13.6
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

/// /trajectory bytes per stored row before compression: every Sample field but
/// the step number is a column (SPEC §9).
constexpr std::size_t kTrajectoryRowBytes = io::kTrajectoryRowValues * sizeof(double);
/// A larger trajectory is refused before any file is created: 2 GiB is about 4
/// million rows (400 s at dt = 1e-4 s stored at every step), more than any plot
/// needs; the metrics use every step whatever is stored.
constexpr double kMaxTrajectoryBytes = 2.0 * (1 << 30);

double projected_trajectory_bytes(const Scenario& scenario) {
  if (!scenario.output.trajectory) return 0.0;
  return static_cast<double>(scenario.trajectory_rows()) * static_cast<double>(kTrajectoryRowBytes);
}

/// Refuses an absurd trajectory with its projected size and the --every that fits.
void require_sane_trajectory(const Scenario& scenario, const std::string& scenario_path) {
  const double bytes = projected_trajectory_bytes(scenario);
  if (bytes <= kMaxTrajectoryBytes) return;
  constexpr double kRowBytes = static_cast<double>(kTrajectoryRowBytes);
  // rows <= N / every + 2, so this every keeps the size under the limit.
  const double fitting_every = std::ceil(static_cast<double>(scenario.steps()) * kRowBytes /
                                         (kMaxTrajectoryBytes - 2.0 * kRowBytes));
  throw io::ScenarioError(fmt::format(
      "{}: the trajectory would take {:.3g} GiB ({} steps stored every {}), over the {:g} GiB "
      "limit; store fewer rows with --every {:.0f} or more, or pass --no-trajectory",
      scenario_path, bytes / (1 << 30), scenario.steps(), scenario.output.every,
      kMaxTrajectoryBytes / (1 << 30), fitting_every));
}

/// Why no result can be written at `output`, found before anything is created.
/// The writer puts a temporary file beside `output` and renames it over `output`
/// (SPEC §8), so the folder must be writable and `output` a file if it exists.
std::optional<std::string> output_problem(const fs::path& output, bool default_folder) {
  std::error_code ec;
  const fs::file_status status = fs::status(output, ec);
  if (fs::is_directory(status)) return fmt::format("the output '{}' is a folder", output.string());
  // Renaming over a device or a pipe would replace it (think of -o /dev/null as root).
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    return fmt::format("the output '{}' exists and is not a regular file", output.string());
  }
  // The temporary name adds "." and ".tmp-<pid>" to the file name.
  constexpr std::size_t kTemporaryNameExtra = 16;
  const std::string name = output.filename().string();
  if (name.size() + kTemporaryNameExtra > NAME_MAX) {
    return fmt::format("the output file name is {} bytes long; at most {} fit", name.size(),
                       NAME_MAX - kTemporaryNameExtra);
  }
  const fs::path folder = output.has_parent_path() ? output.parent_path() : fs::path(".");
  const fs::file_status folder_status = fs::status(folder, ec);
  if (!fs::exists(folder_status)) {
    // The default results/ folder is created on demand; an explicit one must exist.
    if (default_folder) return std::nullopt;
    return fmt::format("the output folder '{}' does not exist", folder.string());
  }
  if (!fs::is_directory(folder_status)) {
    return fmt::format("the output folder '{}' is not a folder", folder.string());
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    return fmt::format("cannot write in the output folder '{}': {}", folder.string(),
                       std::strerror(errno));
  }
  return std::nullopt;
}

void print_warnings(const Scenario& scenario) {
  for (const std::string& warning : gain_warnings(scenario)) {
    fmt::print(stderr, "quadsim: warning: {}\n", warning);
  }
}

/// SPEC §8's exit code of a run whose result is written, and where it went.
int report_written(const RunArguments& args, const RunResult& result, const fs::path& output) {
  if (result.status == RunStatus::diverged) {
    fmt::print(stderr, "quadsim: {}\nquadsim: wrote what it had to {}\n", result.status_detail,
               output.string());
    return kDiverged;
  }
  if (!args.quiet) fmt::print(stderr, "quadsim: wrote {}\n", output.string());
  return kSuccess;
}

/// --verify-step (SPEC §13.6), after the run at dt has written its result: runs
/// dt/2, prints both in the run's format and warns about what moved. The exit
/// code stays the dt run's; only an interruption of the dt/2 run changes it.
int finish_with_step_check(const RunArguments& args, const Scenario& half_step,
                           const RunResult& result, const fs::path& output) {
  const StepCheck check = check_step(half_step, result, stop_requested);
  if (check.at_half_dt.status == RunStatus::interrupted) {
    fmt::print(stderr, "quadsim: {} in the dt/2 run of --verify-step; the result at dt is in {}\n",
               check.at_half_dt.status_detail, output.string());
    return kInterrupted;
  }
  if (!args.quiet) {
    // csv and json carry the run's own values in the comparison; the text table
    // follows the run's tables.
    if (args.format == io::TableFormat::table) {
      fmt::print("{}", io::format_metrics(result.metrics, args.format));
    }
    fmt::print("{}", format_step_check(check, args.format));
    std::fflush(stdout);
  }
  for (const std::string& warning : step_check_warnings(check)) {
    fmt::print(stderr, "quadsim: warning: {}\n", warning);
  }
  return report_written(args, result, output);
}

/// Maps the heap that every run touches in one call (start-up): on this
/// project's virtual machine the kernel maps a range of fresh pages for about
/// half of what faulting them in one at a time costs (1.7 against 3.6 us a page,
/// MADV_POPULATE_WRITE against first touch). About 0.46 MiB of it are the
/// libraries' small objects, the rest the 516 KiB table that H5Fcreate allocates
/// for HDF5's metadata cache, which the raised mmap threshold puts on the heap
/// rather than in a mapping of its own. Freed to the top of the heap, which the
/// raised trim threshold keeps, so that the next allocations use these pages.
void map_run_heap() {
  constexpr std::size_t kRunHeapBytes = 896 * 1024;  // less than the shortest run uses
  constexpr int kKeptBytes = 4 << 20;
  mallopt(M_MMAP_THRESHOLD, kKeptBytes);
  mallopt(M_TRIM_THRESHOLD, kKeptBytes);
  void* block = std::malloc(kRunHeapBytes);
  if (block == nullptr) return;
  const std::uintptr_t page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const std::uintptr_t first = (reinterpret_cast<std::uintptr_t>(block) + page - 1) & ~(page - 1);
  const std::uintptr_t last = (reinterpret_cast<std::uintptr_t>(block) + kRunHeapBytes) & ~(page - 1);
  // Before Linux 5.14 this fails, and the pages fault in as before.
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);
  std::free(block);
}

int run_scenario(const RunArguments& args) {
  map_run_heap();
  const Scenario scenario = io::load_scenario_file(args.scenario, collect_overrides(args));
  require_sane_trajectory(scenario, args.scenario);
  if (!args.quiet) print_warnings(scenario);
  std::optional<Scenario> half_step;
  if (args.verify_step) half_step = half_step_scenario(scenario, args.scenario);

  const fs::path output = scenario.output_file();
  std::error_code ec;
  if (fs::equivalent(output, args.scenario, ec)) {
    print_error(fmt::format("the output file '{}' is the scenario itself", output.string()));
    return kUsageError;
  }
  const bool default_folder = scenario.output.file.empty();
  if (const std::optional<std::string> problem = output_problem(output, default_folder)) {
    print_error(*problem);
    return kIoError;
  }
  // Before the first file exists, so that an interruption always finds the writer.
  install_stop_handlers();
  if (default_folder && output.has_parent_path() && !fs::exists(output.parent_path(), ec)) {
    fs::create_directories(output.parent_path(), ec);
    if (ec) {
      print_error(fmt::format("cannot create the output folder '{}': {}",
                              output.parent_path().string(), ec.message()));
      return kIoError;
    }
  }

  io::ResultWriter writer(output, scenario, io::to_yaml(scenario), scenario.output.trajectory);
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

  if (half_step) return finish_with_step_check(args, *half_step, result, output);
  if (!args.quiet) {
    fmt::print("{}", io::format_metrics(result.metrics, args.format));
    std::fflush(stdout);
  }
  return report_written(args, result, output);
}

}  // namespace

bool stop_requested() { return g_stop_requested != 0; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void print_error(const std::string& message) {
  // One line whatever the message carries (HDF5's descriptions embed a ctime()
  // newline), so that scripts can read one error per line.
  std::string line = message;
  std::replace_if(line.begin(), line.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  fmt::print(stderr, "quadsim: error: {}\n", line);
}

void add_format_option(CLI::App& command, io::TableFormat& format) {
  static const std::map<std::string, io::TableFormat> kChoices = {
      {"table", io::TableFormat::table},
      {"csv", io::TableFormat::csv},
      {"json", io::TableFormat::json}};
  command.add_option("--format", format, "Table format: table, csv or json")
      ->transform(CLI::CheckedTransformer(kChoices, CLI::ignore_case));
}

Command add_run_options(CLI::App& run) {
  auto args = std::make_shared<RunArguments>();
  run.add_option("scenario", args->scenario, "Scenario YAML file")->required();
  run.add_option("-o,--output", args->output,
                 "Result file (default: output.file, or results/<name>.h5)");
  run.add_option("--set", args->sets,
                 "Override a key: --set controller.k1=0.8 (repeatable; the value is YAML)")
      ->take_all();
  run.add_option("--every", args->every, "Store every Nth step in /trajectory")
      ->check(CLI::PositiveNumber);
  run.add_flag("--no-trajectory", args->no_trajectory, "Write metrics only, no /trajectory");
  add_format_option(run, args->format);
  run.add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  run.add_flag("--verify-step", args->verify_step,
               "Also run at dt/2 (metrics only): print both values and the relative change of "
               "every metric, warn when an ISE, IAE or FIT moves by more than 1 %");
  return {&run, [args] { return run_scenario(*args); }};
}

Command add_validate_options(CLI::App& validate) {
  auto path = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  validate.add_option("scenario", *path, "Scenario YAML file")->required();
  validate.add_option("--set", *sets, "Override a key, as for run")->take_all();
  return {&validate, [path, sets] {
            const Scenario scenario = io::load_scenario_file(*path, parse_overrides(*sets));
            require_sane_trajectory(scenario, *path);
            print_warnings(scenario);
            fmt::print("{}: ok ({} steps of {} s with {}, output {})\n", *path, scenario.steps(),
                       scenario.simulation.dt,
                       name_of(kIntegratorNames, scenario.simulation.integrator),
                       scenario.output_file());
            return static_cast<int>(kSuccess);
          }};
}

}  // namespace quadsim::cli
