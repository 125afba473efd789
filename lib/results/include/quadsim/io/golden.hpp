// Comparing a result's metrics with a golden table (long CSV of SPEC §9).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "quadsim/io/metrics_format.hpp"

namespace quadsim::io {

/// Reads `table,name,metric,value` rows; throws ScenarioError-like
/// std::runtime_error naming the file and line on a malformed row.
std::vector<MetricRow> read_metric_csv(const std::filesystem::path& path);

/// |got - golden| <= atol + rtol |golden|. Without an explicit rtol, each metric
/// takes the agreement tolerance of SPEC §6.
struct Tolerance {
  std::optional<double> rtol;
  double atol = 1e-12;
  [[nodiscard]] double relative_for(const std::string& metric) const;
};

struct MetricDifference {
  std::string table, name, metric;
  std::optional<double> golden;  // empty: the golden table has no such metric
  std::optional<double> got;     // empty: the result has no such metric
  double relative = 0.0;      // |got - golden| / |golden|
  double rtol = 0.0;          // the tolerance it was held to
};

/// Differences beyond tolerance, plus rows only one side has (relative = inf).
std::vector<MetricDifference> compare_metrics(const std::vector<MetricRow>& golden,
                                              const std::vector<MetricRow>& got,
                                              const Tolerance& tolerance);

/// The readable diff: one aligned line per difference, or nothing.
std::string format_differences(const std::vector<MetricDifference>& differences);

}  // namespace quadsim::io
