#include "quadsim/io/golden.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

namespace quadsim::io {

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::optional<double> parse_number(const std::string& text) {
  if (text == "nan" || text == "NaN") return std::numeric_limits<double>::quiet_NaN();
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

using RowKey = std::tuple<std::string, std::string, std::string>;

}  // namespace

std::vector<MetricRow> read_metric_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read golden table '{}'", path.string()));
  std::vector<MetricRow> rows;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    if (line == "table,name,metric,value") continue;
    const std::vector<std::string> fields = split_csv_line(line);
    const std::optional<double> value =
        fields.size() == 4 ? parse_number(fields[3]) : std::optional<double>{};
    if (!value) {
      throw std::runtime_error(fmt::format(
          "{}:{}: expected 'table,name,metric,value' with a number, got '{}'", path.string(),
          line_number, line));
    }
    rows.push_back({fields[0], fields[1], fields[2], *value});
  }
  if (rows.empty()) {
    throw std::runtime_error(fmt::format("golden table '{}' has no rows", path.string()));
  }
  return rows;
}

double Tolerance::relative_for(const std::string& metric) const {
  if (rtol) return *rtol;
  // SPEC §6: with sign switching a last-bit difference can flip one sign at one
  // stage; integrated metrics then move by up to ~2e-5 relative, the chattering
  // index by up to ~1e-3. Single-sample metrics (max, final) move like the
  // integrals but without averaging, hence the looser bound.
  if (metric == "FIT" || metric == "FIT_lumped") return 1e-6;
  if (metric == "total_variation") return 1e-2;
  if (metric == "max_abs" || metric == "final_abs") return 1e-3;
  return 1e-4;
}

std::vector<MetricDifference> compare_metrics(const std::vector<MetricRow>& golden,
                                              const std::vector<MetricRow>& got,
                                              const Tolerance& tolerance) {
  std::map<RowKey, double> got_by_key;
  for (const MetricRow& row : got) got_by_key[{row.table, row.name, row.metric}] = row.value;

  std::vector<MetricDifference> differences;
  std::map<RowKey, bool> seen;
  for (const MetricRow& row : golden) {
    const RowKey key{row.table, row.name, row.metric};
    seen[key] = true;
    const double rtol = tolerance.relative_for(row.metric);
    MetricDifference diff{row.table, row.name, row.metric, row.value, {}, 0.0, rtol};
    const auto it = got_by_key.find(key);
    if (it == got_by_key.end()) {
      diff.relative = std::numeric_limits<double>::infinity();
      differences.push_back(diff);
      continue;
    }
    diff.got = it->second;
    const double g = row.value, v = it->second;
    if (std::isnan(g) && std::isnan(v)) continue;
    const double delta = std::abs(v - g);
    diff.relative = g != 0.0 ? delta / std::abs(g)
                             : (delta == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
    if (std::isnan(g) != std::isnan(v) || !(delta <= tolerance.atol + rtol * std::abs(g))) {
      differences.push_back(diff);
    }
  }
  for (const MetricRow& row : got) {
    if (seen.count({row.table, row.name, row.metric}) != 0) continue;
    differences.push_back({row.table, row.name, row.metric, {}, row.value,
                           std::numeric_limits<double>::infinity(), 0.0});
  }
  return differences;
}

std::string format_differences(const std::vector<MetricDifference>& differences) {
  if (differences.empty()) return {};
  std::string out = fmt::format("{:<12} {:<6} {:<16} {:>24} {:>24} {:>10} {:>8}\n", "table",
                                "name", "metric", "golden", "got", "rel.diff", "rtol");
  for (const MetricDifference& d : differences) {
    const std::string golden = d.golden ? csv_number(*d.golden) : "(not in golden)";
    const std::string got = d.got ? csv_number(*d.got) : "(missing)";
    out += fmt::format("{:<12} {:<6} {:<16} {:>24} {:>24} {:>10.3g} {:>8.0e}\n", d.table, d.name,
                       d.metric, golden, got, d.relative, d.rtol);
  }
  return out;
}

}  // namespace quadsim::io
