// Monte Carlo statistics of a sweep: the aggregate table over seeds, the paired
// comparison along one key, and Student's t for their intervals.
#include "quadsim/sweep/statistics.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// The two-sided 95 % interval: the 0.975 quantile of t.
constexpr double kConfidenceQuantile = 0.975;

const std::vector<std::string> kStatisticColumns = {"runs", "n",   "excluded", "mean",   "sd",
                                                    "min",  "max", "ci_low",   "ci_high"};

}  // namespace

double student_t_quantile(double p, double df) {
  if (!(p > 0.0) || !(p < 1.0) || !(df > 0.0)) return kNaN;
  return boost::math::quantile(boost::math::students_t_distribution<double>(df), p);
}

SampleStatistics describe_sample(const std::vector<double>& sample, std::size_t runs) {
  SampleStatistics s;
  s.runs = runs;
  s.n = sample.size();
  if (sample.empty()) {
    s.mean = s.sd = s.min = s.max = s.ci_low = s.ci_high = kNaN;
    return s;
  }
  const bool undefined =
      std::any_of(sample.begin(), sample.end(), [](double value) { return std::isnan(value); });
  // Summed about the first value: equal values give exactly that value, sd 0.
  const double shift = sample.front();
  double sum = 0.0;
  for (const double value : sample) sum += value - shift;
  const auto n = static_cast<double>(sample.size());
  s.mean = undefined ? kNaN : shift + sum / n;
  s.min = undefined ? kNaN : *std::min_element(sample.begin(), sample.end());
  s.max = undefined ? kNaN : *std::max_element(sample.begin(), sample.end());
  if (sample.size() < 2 || undefined) {
    s.sd = s.ci_low = s.ci_high = kNaN;
    return s;
  }
  double squares = 0.0;  // two passes: no cancellation
  for (const double value : sample) squares += (value - s.mean) * (value - s.mean);
  s.sd = std::sqrt(squares / (n - 1.0));
  const double half_width = student_t_quantile(kConfidenceQuantile, n - 1.0) * s.sd / std::sqrt(n);
  s.ci_low = s.mean - half_width;
  s.ci_high = s.mean + half_width;
  return s;
}

namespace {

/// Index of `key` in the table's parameters, if swept.
std::optional<std::size_t> parameter_index(const SummaryTable& summary, std::string_view key) {
  const auto it = std::find(summary.parameters.begin(), summary.parameters.end(), key);
  if (it == summary.parameters.end()) return std::nullopt;
  return static_cast<std::size_t>(it - summary.parameters.begin());
}

/// The runs of a table grouped by the values of the parameters at `keys`, groups
/// in order of their first run.
struct Grouping {
  std::vector<std::size_t> keys;  // parameter indices
  std::vector<std::vector<std::string>> values;
  std::vector<std::vector<const SummaryRow*>> rows;
};

Grouping group_rows(const SummaryTable& summary, const std::vector<std::size_t>& keys) {
  Grouping grouping{keys, {}, {}};
  std::map<std::vector<std::string>, std::size_t> index;
  for (const SummaryRow& row : summary.rows) {
    std::vector<std::string> values;
    for (const std::size_t key : keys) values.push_back(row.values[key]);
    const auto [it, inserted] = index.try_emplace(values, grouping.values.size());
    if (inserted) {
      grouping.values.push_back(std::move(values));
      grouping.rows.emplace_back();
    }
    grouping.rows[it->second].push_back(&row);
  }
  return grouping;
}

/// Every parameter index but those named.
std::vector<std::size_t> other_parameters(const SummaryTable& summary,
                                          const std::vector<std::string_view>& left_out) {
  std::vector<std::size_t> keys;
  for (std::size_t p = 0; p < summary.parameters.size(); ++p) {
    if (std::find(left_out.begin(), left_out.end(), summary.parameters[p]) == left_out.end()) {
      keys.push_back(p);
    }
  }
  return keys;
}

std::vector<std::string> names_of(const SummaryTable& summary,
                                  const std::vector<std::size_t>& keys) {
  std::vector<std::string> names;
  for (const std::size_t key : keys) names.push_back(summary.parameters[key]);
  return names;
}

bool completed(const SummaryRow* row) {
  return row != nullptr && row->status == kStatusCompleted && !row->metrics.empty();
}

/// The text cells and statistic cells of one file row.
void append_statistics(std::vector<std::string>& cells, const SampleStatistics& s) {
  cells.push_back(fmt::format("{}", s.runs));
  cells.push_back(fmt::format("{}", s.n));
  cells.push_back(fmt::format("{}", s.excluded()));
  for (const double value : {s.mean, s.sd, s.min, s.max, s.ci_low, s.ci_high}) {
    cells.push_back(io::csv_number(value));
  }
}

/// Columns of the HDF5 form: the leading text columns (key values as numbers
/// when they all are), then metric and the statistics.
std::vector<TableColumn> h5_columns(const std::vector<std::string>& leading_names,
                                    const std::vector<std::vector<std::string>>& leading,
                                    const std::vector<const std::vector<SampleStatistics>*>& rows) {
  std::vector<TableColumn> columns;
  for (std::size_t c = 0; c < leading_names.size(); ++c) {
    std::vector<std::string> texts;
    for (const auto& row : leading) {
      for (std::size_t m = 0; m < metric_columns().size(); ++m) texts.push_back(row[c]);
    }
    columns.push_back(value_column(leading_names[c], std::move(texts)));
  }
  std::vector<std::string> metric;
  std::vector<std::int64_t> runs;
  std::vector<std::int64_t> n;
  std::vector<std::int64_t> excluded;
  std::vector<std::vector<double>> numbers(6);
  for (const auto* statistics : rows) {
    for (std::size_t m = 0; m < metric_columns().size(); ++m) {
      const SampleStatistics& s = (*statistics)[m];
      metric.push_back(metric_columns()[m]);
      runs.push_back(static_cast<std::int64_t>(s.runs));
      n.push_back(static_cast<std::int64_t>(s.n));
      excluded.push_back(static_cast<std::int64_t>(s.excluded()));
      const double values[] = {s.mean, s.sd, s.min, s.max, s.ci_low, s.ci_high};
      for (std::size_t i = 0; i < numbers.size(); ++i) numbers[i].push_back(values[i]);
    }
  }
  columns.push_back({"metric", std::move(metric)});
  columns.push_back({kStatisticColumns[0], std::move(runs)});
  columns.push_back({kStatisticColumns[1], std::move(n)});
  columns.push_back({kStatisticColumns[2], std::move(excluded)});
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    columns.push_back({kStatisticColumns[3 + i], std::move(numbers[i])});
  }
  return columns;
}

std::string table_csv(const std::vector<std::string>& header,
                      const std::vector<std::vector<std::string>>& leading,
                      const std::vector<const std::vector<SampleStatistics>*>& rows) {
  std::string out = csv_record(header);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t m = 0; m < metric_columns().size(); ++m) {
      std::vector<std::string> cells = leading[r];
      cells.push_back(metric_columns()[m]);
      append_statistics(cells, (*rows[r])[m]);
      out += csv_record(cells);
    }
  }
  return out;
}

void write_csv_or_h5(const fs::path& path, const std::string& csv, std::string_view format,
                     std::string_view dataset, const std::vector<TableColumn>& columns) {
  if (path.extension() == ".h5") {
    write_table_h5(path, format, dataset, columns);
  } else {
    write_file_atomically(path, csv);
  }
}

std::vector<std::string> with_statistic_columns(std::vector<std::string> leading) {
  leading.emplace_back("metric");
  leading.insert(leading.end(), kStatisticColumns.begin(), kStatisticColumns.end());
  return leading;
}

}  // namespace

StatisticsTable aggregate_statistics(const SummaryTable& summary) {
  const Grouping grouping = group_rows(summary, other_parameters(summary, {kSeedKey}));
  StatisticsTable table;
  table.keys = names_of(summary, grouping.keys);
  for (std::size_t g = 0; g < grouping.values.size(); ++g) {
    StatisticsGroup group{grouping.values[g], {}};
    for (std::size_t m = 0; m < metric_columns().size(); ++m) {
      std::vector<double> sample;
      for (const SummaryRow* row : grouping.rows[g]) {
        if (completed(row)) sample.push_back(row->metrics[m]);
      }
      group.metrics.push_back(describe_sample(sample, grouping.rows[g].size()));
    }
    table.groups.push_back(std::move(group));
  }
  return table;
}

PairedTable paired_comparison(const SummaryTable& summary, const std::string& key) {
  if (key == kSeedKey) {
    throw io::ScenarioError(
        "paired comparison along seed: seed is what pairs the runs; name the key to compare along, "
        "such as "
        "controller.switching");
  }
  const std::optional<std::size_t> compared = parameter_index(summary, key);
  if (!compared) {
    throw io::ScenarioError(fmt::format(
        "paired comparison along {}: not a swept key (swept: {})", key,
        summary.parameters.empty() ? std::string("none")
                                   : fmt::format("{}", fmt::join(summary.parameters, ", "))));
  }
  std::vector<std::string> values;  // of `key`, in run order; values.front() is the baseline
  for (const SummaryRow& row : summary.rows) {
    if (std::find(values.begin(), values.end(), row.values[*compared]) == values.end()) {
      values.push_back(row.values[*compared]);
    }
  }
  if (values.size() < 2) {
    throw io::ScenarioError(fmt::format(
        "paired comparison along {}: {}", key,
        values.empty() ? std::string("the table has no runs")
                       : fmt::format("the table has a single value of it ({})", values.front())));
  }
  const std::optional<std::size_t> seed = parameter_index(summary, kSeedKey);
  const Grouping grouping = group_rows(summary, other_parameters(summary, {kSeedKey, key}));

  PairedTable table;
  table.key = key;
  table.baseline = values.front();
  table.keys = names_of(summary, grouping.keys);
  bool any_pair_possible = false;
  for (std::size_t g = 0; g < grouping.values.size(); ++g) {
    // seed text -> run of each value of `key` at that seed.
    std::vector<std::string> seeds;
    std::map<std::string, std::vector<const SummaryRow*>> runs_at;
    for (const SummaryRow* row : grouping.rows[g]) {
      const std::string at_seed = seed ? row->values[*seed] : std::string();
      auto [it, inserted] = runs_at.try_emplace(at_seed, values.size(), nullptr);
      if (inserted) seeds.push_back(at_seed);
      const std::size_t v = static_cast<std::size_t>(
          std::find(values.begin(), values.end(), row->values[*compared]) - values.begin());
      if (it->second[v] != nullptr) {
        throw io::ScenarioError(
            fmt::format("paired comparison along {}: runs {} and {} have the same values of every "
                        "swept key, so which to "
                        "pair is ambiguous",
                        key, it->second[v]->run, row->run));
      }
      it->second[v] = row;
    }
    for (std::size_t v = 1; v < values.size(); ++v) {
      PairedGroup group{grouping.values[g], values[v], {}};
      std::size_t runs = 0;
      for (const std::string& at_seed : seeds) {
        const auto& pair = runs_at[at_seed];
        runs += pair[0] != nullptr || pair[v] != nullptr ? 1 : 0;
        any_pair_possible = any_pair_possible || (pair[0] != nullptr && pair[v] != nullptr);
      }
      if (runs == 0) continue;  // this value does not occur in this group
      for (std::size_t m = 0; m < metric_columns().size(); ++m) {
        std::vector<double> differences;
        for (const std::string& at_seed : seeds) {
          const auto& pair = runs_at[at_seed];
          if (completed(pair[0]) && completed(pair[v])) {
            differences.push_back(pair[v]->metrics[m] - pair[0]->metrics[m]);
          }
        }
        group.metrics.push_back(describe_sample(differences, runs));
      }
      table.groups.push_back(std::move(group));
    }
  }
  if (!any_pair_possible && !summary.rows.empty()) {
    throw io::ScenarioError(fmt::format(
        "paired comparison along {}: no seed has both a run with {} = {} and one with another "
        "value at equal values of the other swept keys (runs missing, or {} varies together "
        "with another key as in a zip)",
        key, key, table.baseline, key));
  }
  return table;
}

std::vector<std::string> statistics_columns(const StatisticsTable& table) {
  return with_statistic_columns(table.keys);
}

std::vector<std::string> paired_columns(const PairedTable& table) {
  std::vector<std::string> leading = table.keys;
  leading.push_back(table.key);
  leading.emplace_back("baseline");
  return with_statistic_columns(std::move(leading));
}

namespace {

struct FileRows {
  std::vector<std::vector<std::string>> leading;
  std::vector<const std::vector<SampleStatistics>*> statistics;
};

FileRows file_rows(const StatisticsTable& table) {
  FileRows rows;
  for (const StatisticsGroup& group : table.groups) {
    rows.leading.push_back(group.values);
    rows.statistics.push_back(&group.metrics);
  }
  return rows;
}

FileRows file_rows(const PairedTable& table) {
  FileRows rows;
  for (const PairedGroup& group : table.groups) {
    std::vector<std::string> leading = group.values;
    leading.push_back(group.value);
    leading.push_back(table.baseline);
    rows.leading.push_back(std::move(leading));
    rows.statistics.push_back(&group.metrics);
  }
  return rows;
}

/// The header's leading columns: everything before `metric`.
std::vector<std::string> leading_names(std::vector<std::string> header) {
  header.resize(header.size() - 1 - kStatisticColumns.size());
  return header;
}

}  // namespace

std::string statistics_csv(const StatisticsTable& table) {
  const FileRows rows = file_rows(table);
  return table_csv(statistics_columns(table), rows.leading, rows.statistics);
}

std::string paired_csv(const PairedTable& table) {
  const FileRows rows = file_rows(table);
  return table_csv(paired_columns(table), rows.leading, rows.statistics);
}

void write_statistics(const std::filesystem::path& path, const StatisticsTable& table) {
  const FileRows rows = file_rows(table);
  const std::vector<std::string> header = statistics_columns(table);
  write_csv_or_h5(path, table_csv(header, rows.leading, rows.statistics),
                  "quadsim-sweep-statistics", "statistics",
                  h5_columns(leading_names(header), rows.leading, rows.statistics));
}

void write_paired(const std::filesystem::path& path, const PairedTable& table) {
  const FileRows rows = file_rows(table);
  const std::vector<std::string> header = paired_columns(table);
  write_csv_or_h5(path, table_csv(header, rows.leading, rows.statistics), "quadsim-sweep-paired",
                  "paired", h5_columns(leading_names(header), rows.leading, rows.statistics));
}

bool wants_statistics(const SweepSpec& spec) {
  if (spec.statistics.requested) return true;
  const auto sweeps_seed = [](const std::vector<Axis>& axes) {
    return std::any_of(axes.begin(), axes.end(), [](const Axis& a) { return a.key == kSeedKey; });
  };
  return sweeps_seed(spec.grid) || sweeps_seed(spec.zip);
}

std::vector<std::string> sweep_statistics_files(const SweepSpec& spec) {
  if (!wants_statistics(spec)) return {};
  std::vector<std::string> files = {"statistics.csv", "statistics.h5"};
  if (!spec.statistics.paired.empty()) files.insert(files.end(), {"paired.csv", "paired.h5"});
  return files;
}

void write_sweep_statistics(const std::filesystem::path& dir, const SweepSpec& spec,
                            const SummaryTable& summary) {
  if (!wants_statistics(spec)) return;
  const StatisticsTable statistics = aggregate_statistics(summary);
  write_statistics(dir / "statistics.csv", statistics);
  write_statistics(dir / "statistics.h5", statistics);
  if (spec.statistics.paired.empty()) return;
  PairedTable paired;
  try {
    paired = paired_comparison(summary, spec.statistics.paired);
  } catch (const io::ScenarioError& error) {
    throw io::ScenarioError(
        fmt::format("{}: statistics.paired: {}", spec.statistics.paired_location, error.what()));
  }
  write_paired(dir / "paired.csv", paired);
  write_paired(dir / "paired.h5", paired);
}

void remove_sweep_statistics(const std::filesystem::path& dir) {
  std::error_code ignored;
  for (const char* name : {"statistics.csv", "statistics.h5", "paired.csv", "paired.h5"}) {
    fs::remove(dir / name, ignored);
  }
}

}  // namespace quadsim::sweep
