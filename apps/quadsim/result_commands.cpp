// `quadsim metrics` and `quadsim check`: commands that read results.
#include <fmt/format.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadsim/io/golden.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::cli {

namespace {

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
  const bool completed = stored.status == "completed";
  if (!completed) {
    fmt::print("{}: status {} ({})\n", result_path, stored.status, stored.status_detail);
  }
  if (differences.empty() && completed) {
    fmt::print("{}: all {} metrics match {}\n", result_path, golden.size(), golden_path);
    return kSuccess;
  }
  fmt::print("{}", io::format_differences(differences));
  fmt::print("{}: {} of {} metrics differ from {}\n", result_path, differences.size(),
             golden.size(), golden_path);
  return kCheckFailed;
}

}  // namespace

Command add_metrics_options(CLI::App& metrics) {
  auto path = std::make_shared<std::string>();
  auto format = std::make_shared<io::TableFormat>(io::TableFormat::table);
  metrics.add_option("result", *path, "HDF5 result file")->required();
  add_format_option(metrics, *format);
  return {&metrics, [path, format] { return print_stored_metrics(*path, *format); }};
}

Command add_check_options(CLI::App& check) {
  struct CheckArguments {
    std::string result, golden;
    double rtol = 0.0;
    io::Tolerance tolerance;
  };
  auto args = std::make_shared<CheckArguments>();
  check.add_option("result", args->result, "HDF5 result file")->required();
  check.add_option("golden", args->golden, "Golden table (table,name,metric,value)")->required();
  CLI::Option* rtol = check.add_option(
      "--rtol", args->rtol,
      "Relative tolerance for every metric (default: SPEC §6 per metric: 1e-4 integrals, "
      "1e-6 FIT, 1e-2 total variation, 1e-3 max/final)");
  rtol->check(CLI::NonNegativeNumber);
  check.add_option("--atol", args->tolerance.atol, "Absolute tolerance (default 1e-12)")
      ->check(CLI::NonNegativeNumber);
  return {&check, [args, rtol] {
            if (rtol->count() > 0) args->tolerance.rtol = args->rtol;
            return check_result(args->result, args->golden, args->tolerance);
          }};
}

}  // namespace quadsim::cli
