// Monte Carlo statistics of a sweep: the aggregate table over seeds
// and the paired comparison along one key, from the rows of a SummaryTable, so
// `quadsim sweep` and `quadsim collect` (shards) give the same numbers.
//
// statistics.csv / statistics.h5 (/statistics), one row per group and metric:
//
//   <each swept key but seed>, metric, runs, n, excluded, mean, sd, min, max, ci_low, ci_high
//
// A group is the runs that share the values of every swept key except `seed`,
// in order of their first run; `runs` of them are in the table, n completed
// (their metrics enter), excluded = runs - n (diverged or error). sd is the
// sample standard deviation (n - 1); the 95 % confidence interval of the mean
// is mean -+ t s/sqrt(n), t the 0.975 quantile of Student's t with n - 1
// degrees of freedom. n < 2 leaves sd and the interval nan (n = 0: all nan).
//
// paired.csv / paired.h5 (/paired) along KEY, whose first value (the first in
// run order, which is the sweep file's first listed) is the baseline:
//
//   <each swept key but seed and KEY>, KEY, baseline, metric, runs, n, excluded,
//   mean, sd, min, max, ci_low, ci_high
//
// one row per group of the other keys, value of KEY other than the baseline and
// metric: the statistics of the per-seed differences value - baseline over the
// n seeds at which both runs completed; `runs` is the seeds either run exists
// for, excluded = runs - n.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/sweep/summary.hpp"
#include "quadsim/sweep/sweep_file.hpp"

namespace quadsim::sweep {

/// Statistics of one sample of one metric (the mean ± t·s/√n rule above).
struct SampleStatistics {
  std::size_t runs = 0;  // in the group
  std::size_t n = 0;     // of them in the sample
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation, n - 1
  double min = 0.0;
  double max = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
  [[nodiscard]] std::size_t excluded() const { return runs - n; }
};

/// n, mean, sd (n - 1), min, max and the 95 % interval of `sample`; `runs` is
/// recorded as given. A nan value makes everything but n nan.
SampleStatistics describe_sample(const std::vector<double>& sample, std::size_t runs);

/// One group: its key values and one SampleStatistics per metric_columns().
struct StatisticsGroup {
  std::vector<std::string> values;  // one per StatisticsTable::keys, YAML text
  std::vector<SampleStatistics> metrics;
};

struct StatisticsTable {
  std::vector<std::string> keys;  // grouping keys: the swept keys but seed
  std::vector<StatisticsGroup> groups;
};

/// The aggregate table of `summary`.
StatisticsTable aggregate_statistics(const SummaryTable& summary);

struct PairedGroup {
  std::vector<std::string> values;        // one per PairedTable::keys
  std::string value;                      // the compared value of PairedTable::key
  std::vector<SampleStatistics> metrics;  // of value - baseline, per metric_columns()
};

struct PairedTable {
  std::string key;                // compared along
  std::string baseline;           // its first value
  std::vector<std::string> keys;  // grouping keys: the swept keys but seed and `key`
  std::vector<PairedGroup> groups;
};

/// The paired comparison of `summary` along `key`. Throws io::ScenarioError when
/// `key` is not swept, is `seed`, takes one value, or never shares the other
/// keys' values with its baseline (it varies with another key, as in a zip); and
/// when two runs of one group, value and seed leave the pairs ambiguous.
PairedTable paired_comparison(const SummaryTable& summary, const std::string& key);

/// Column names of the two tables' files.
std::vector<std::string> statistics_columns(const StatisticsTable& table);
std::vector<std::string> paired_columns(const PairedTable& table);

std::string statistics_csv(const StatisticsTable& table);
std::string paired_csv(const PairedTable& table);

/// The table as CSV, or as the compound dataset /statistics (/paired) when `path`
/// ends in .h5 (root attribute format = quadsim-sweep-statistics or
/// quadsim-sweep-paired, format_version = 1). Atomic; throws io::ResultFileError.
void write_statistics(const std::filesystem::path& path, const StatisticsTable& table);
void write_paired(const std::filesystem::path& path, const PairedTable& table);

/// Whether `quadsim sweep` writes the statistics: the sweep varies seed or has a
/// `statistics` section. (A shard writes none: `quadsim collect` does.)
bool wants_statistics(const SweepSpec& spec);

/// The files written by write_sweep_statistics, relative to the sweep folder.
std::vector<std::string> sweep_statistics_files(const SweepSpec& spec);

/// DIR/statistics.{csv,h5}, and DIR/paired.{csv,h5} with statistics.paired, of a
/// finished sweep's table.
void write_sweep_statistics(const std::filesystem::path& dir, const SweepSpec& spec,
                            const SummaryTable& summary);

/// Removes the statistics files an earlier sweep left in DIR.
void remove_sweep_statistics(const std::filesystem::path& dir);

/// The p quantile of Student's t with `df` > 0 degrees of freedom (0 < p < 1),
/// by Boost.Math; NaN outside those ranges. Exposed for its tests.
double student_t_quantile(double p, double df);

}  // namespace quadsim::sweep
