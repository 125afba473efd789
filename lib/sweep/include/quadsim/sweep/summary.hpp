// The aggregate table of a sweep: one row per run, as DIR/summary.csv
// and as the compound dataset /summary of DIR/summary.h5. Columns:
//
//   run, hash, status, <each swept key>, <table>.<name>.<metric> ...
//
// in the order of io::metric_rows (tracking.phi.ISE, ..., control.uy.max_abs).
// Rows are sorted by run. Metric cells have 17 significant digits (round trip);
// a run with status "error" has empty metric cells (NaN in summary.h5).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "quadsim/core/metrics.hpp"

namespace quadsim::sweep {

/// Row statuses: a result file's "completed" or "diverged", or "error" for a run
/// that could not produce one (its detail goes to stderr).
inline constexpr std::string_view kStatusCompleted = "completed";
inline constexpr std::string_view kStatusDiverged = "diverged";
inline constexpr std::string_view kStatusError = "error";

struct SummaryRow {
  std::size_t run = 0;
  std::string hash;
  std::string status;
  std::vector<std::string> values;  // one per SummaryTable::parameters, as YAML text
  std::vector<double> metrics;      // one per metric_columns(); empty for "error"
};

struct SummaryTable {
  std::vector<std::string> parameters;
  std::vector<SummaryRow> rows;
};

/// "<table>.<name>.<metric>" for every metric, in io::metric_rows order.
const std::vector<std::string>& metric_columns();

/// The values of metric_columns() for one run.
std::vector<double> metric_values(const MetricTables& tables);

/// The header line's cells: run, hash, status, parameters, metric columns.
std::vector<std::string> summary_columns(const std::vector<std::string>& parameters);

/// The table as CSV text (RFC 4180 quoting where a cell needs it).
std::string summary_csv(const SummaryTable& table);

/// Reads summary_csv() text back; the header must be summary_columns(parameters).
/// Throws io::ResultFileError naming `source_name` and the line.
SummaryTable parse_summary_csv(std::string_view text, std::string_view source_name,
                               const std::vector<std::string>& parameters);

/// /summary as a compound dataset that h5py and pandas read as a table: run as
/// int64, hash and status as fixed-length strings, a parameter as float64 when
/// every value is a number (else a string), metrics as float64. Root attributes
/// format = "quadsim-sweep-summary", format_version = 1, quadsim_version.
/// Written to a temporary file and renamed; throws io::ResultFileError.
void write_summary_h5(const std::filesystem::path& path, const SummaryTable& table);

/// A column of a table written by write_table_h5: whole numbers, numbers or text.
struct TableColumn {
  std::string name;
  std::variant<std::vector<std::int64_t>, std::vector<double>, std::vector<std::string>> cells;
};

/// A column of YAML value texts: numbers when every one is a number, else text.
TableColumn value_column(std::string name, std::vector<std::string> texts);

/// `columns` (of equal length) as the compound dataset `dataset` of a new file:
/// int64, float64, or a fixed-length UTF-8 string as long as the column's longest
/// cell. Root attributes format, format_version = 1, quadsim_version. Written to
/// a temporary file and renamed; throws io::ResultFileError.
void write_table_h5(const std::filesystem::path& path, std::string_view format,
                    std::string_view dataset, const std::vector<TableColumn>& columns);

/// One CSV record with its newline (RFC 4180 quoting where a cell needs it).
std::string csv_record(const std::vector<std::string>& cells);

/// Writes `text` to a temporary file beside `path` and renames it into place, so
/// `path` is never half-written. Throws io::ResultFileError.
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace quadsim::sweep
