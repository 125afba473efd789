// The metric tables as text: aligned tables, long CSV (SPEC §9, also the golden
// file format) and JSON.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/core/metrics.hpp"

namespace quadsim::io {

enum class TableFormat { table, csv, json };
std::optional<TableFormat> parse_table_format(std::string_view name);

/// One number of the long form: table (tracking|disturbance|control), name (channel
/// or input), metric (field name), value.
struct MetricRow {
  std::string table;
  std::string name;
  std::string metric;
  double value = 0.0;
};

/// Every number of the three tables, in channel and input order (SPEC §9).
std::vector<MetricRow> metric_rows(const MetricTables& tables);

/// Inverse of metric_rows; rows it does not know are ignored.
MetricTables tables_from_rows(const std::vector<MetricRow>& rows);

std::string format_metrics(const MetricTables& tables, TableFormat format);

/// CSV value with 17 significant digits (round-trips a double); NaN as "nan".
std::string csv_number(double value);

/// 17 significant digits, printf's "%.17g": the text reads back to the same double.
std::string g17(double value);

/// g17, or null where JSON has no number (NaN, infinity).
std::string json_number(double value);

/// The tables' 6 significant digits; NaN as "n/a".
std::string table_number(double value);

}  // namespace quadsim::io
