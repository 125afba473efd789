// The aggregate table as CSV and as an HDF5 compound dataset.
#include "quadsim/sweep/summary.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>

#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using io::ResultFileError;

constexpr std::size_t kFixedColumns = 3;  // run, hash, status
constexpr std::size_t kHashLength = 12;

fs::path temporary_beside(const fs::path& path) {
  return path.parent_path() / fmt::format(".{}.tmp-{}", path.filename().string(), ::getpid());
}

std::string csv_cell(std::string_view text) {
  const bool plain = text.find_first_of(",\"\r\n") == std::string_view::npos &&
                     (text.empty() || (text.front() != ' ' && text.back() != ' '));
  if (plain) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

/// Splits CSV text into records of cells; `lines` gets each record's first line.
std::vector<std::vector<std::string>> split_csv(std::string_view text, std::string_view source,
                                                std::vector<std::size_t>& lines) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string cell;
  bool quoted = false;
  bool record_open = false;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!record_open) {
      lines.push_back(line);
      record_open = true;
    }
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
    } else if (c == '"' && cell.empty()) {
      quoted = true;
    } else if (c == ',') {
      record.push_back(std::move(cell));
      cell.clear();
    } else if (c == '\n') {
      record.push_back(std::move(cell));
      cell.clear();
      records.push_back(std::move(record));
      record.clear();
      record_open = false;
      ++line;
    } else if (c != '\r') {
      cell += c;
    }
  }
  if (quoted) throw ResultFileError(fmt::format("{}:{}: unterminated quoted cell", source, line));
  if (record_open) {
    record.push_back(std::move(cell));
    records.push_back(std::move(record));
  }
  return records;
}

template <class Number>
bool parse_whole(std::string_view text, Number& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && error == std::errc{} && end == text.data() + text.size();
}

// ---------------------------------------------------------------------------
// HDF5 (C API: the compound type is built from the table's columns at run time).

/// An HDF5 identifier closed on scope exit; a negative id is a failure of `what`.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const char* what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error(what);
  }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  operator hid_t() const { return id_; }  // NOLINT(google-explicit-constructor): used as hid_t

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(what);
}

/// A UTF-8 string type: fixed length (numpy 'S<n>') or variable (h5py str).
Handle string_type(std::size_t length) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type, length), "string size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "string encoding");
  if (length != H5T_VARIABLE) check(H5Tset_strpad(type, H5T_STR_NULLPAD), "string padding");
  return type;
}

void write_string_attribute(hid_t file, const char* name, const std::string& value) {
  const Handle type = string_type(H5T_VARIABLE);
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "attribute space");
  const Handle attribute(H5Acreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                         "attribute");
  const char* text = value.c_str();
  check(H5Awrite(attribute, type, &text), "attribute write");
}

void write_int_attribute(hid_t file, const char* name, int value) {
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose, "attribute space");
  const Handle attribute(H5Acreate2(file, name, H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT),
                         H5Aclose, "attribute");
  check(H5Awrite(attribute, H5T_NATIVE_INT, &value), "attribute write");
}

/// One field of the compound row: a fixed string of `length` bytes, or a number.
struct Field {
  const TableColumn* column = nullptr;
  std::size_t length = 0;  // bytes: 8 for a number, the longest cell for text
  std::size_t offset = 0;
};

const std::vector<std::string>* text_cells(const TableColumn& column) {
  return std::get_if<std::vector<std::string>>(&column.cells);
}

std::size_t column_rows(const TableColumn& column) {
  return std::visit([](const auto& cells) { return cells.size(); }, column.cells);
}

void write_h5(const fs::path& path, std::string_view format, std::string_view dataset_name,
              const std::vector<TableColumn>& columns) {
  const std::size_t rows = columns.empty() ? 0 : column_rows(columns.front());
  std::vector<Field> fields;
  std::size_t row_size = 0;
  for (const TableColumn& column : columns) {
    if (column_rows(column) != rows) throw std::runtime_error("column lengths");
    std::size_t length = sizeof(double);
    if (const auto* texts = text_cells(column)) {
      length = 1;
      for (const std::string& text : *texts) length = std::max(length, text.size());
    }
    fields.push_back({&column, length, row_size});
    row_size += length;
  }

  const Handle row_type(H5Tcreate(H5T_COMPOUND, std::max<std::size_t>(row_size, 1)), H5Tclose,
                        "compound type");
  for (const Field& field : fields) {
    const char* name = field.column->name.c_str();
    if (text_cells(*field.column) != nullptr) {
      const Handle text_type = string_type(field.length);
      check(H5Tinsert(row_type, name, field.offset, text_type), "field");
    } else {
      const bool whole = std::holds_alternative<std::vector<std::int64_t>>(field.column->cells);
      check(H5Tinsert(row_type, name, field.offset, whole ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE),
            "field");
    }
  }

  std::vector<unsigned char> buffer(row_size * rows, 0);
  for (const Field& field : fields) {
    for (std::size_t r = 0; r < rows; ++r) {
      unsigned char* out = buffer.data() + r * row_size + field.offset;
      std::visit(
          [&](const auto& cells) {
            if constexpr (std::is_same_v<std::decay_t<decltype(cells)>, std::vector<std::string>>) {
              std::memcpy(out, cells[r].data(), cells[r].size());
            } else {
              std::memcpy(out, &cells[r], sizeof cells[r]);
            }
          },
          field.column->cells);
    }
  }

  const Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                    "create");
  write_string_attribute(file, "format", std::string(format));
  write_int_attribute(file, "format_version", 1);
  write_string_attribute(file, "quadsim_version", QUADSIM_VERSION);
  const hsize_t extent = rows;
  const Handle space(H5Screate_simple(1, &extent, nullptr), H5Sclose, "dataspace");
  const Handle dataset(H5Dcreate2(file, std::string(dataset_name).c_str(), row_type, space,
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose, "dataset");
  if (rows > 0) {
    check(H5Dwrite(dataset, row_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "write");
  }
}

void rename_into_place(const fs::path& temporary, const fs::path& path) {
  std::error_code error;
  io::replace_file(temporary, path, error);
  if (error) {
    fs::remove(temporary, error);
    throw ResultFileError(fmt::format("cannot move '{}' onto '{}': {}", temporary.string(),
                                      path.string(), error.message()));
  }
}

}  // namespace

const std::vector<std::string>& metric_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> names;
    for (const io::MetricRow& row : io::metric_rows(MetricTables{})) {
      names.push_back(fmt::format("{}.{}.{}", row.table, row.name, row.metric));
    }
    return names;
  }();
  return columns;
}

std::vector<double> metric_values(const MetricTables& tables) {
  std::vector<double> values;
  for (const io::MetricRow& row : io::metric_rows(tables)) values.push_back(row.value);
  return values;
}

std::vector<std::string> summary_columns(const std::vector<std::string>& parameters) {
  std::vector<std::string> columns = {"run", "hash", "status"};
  columns.insert(columns.end(), parameters.begin(), parameters.end());
  columns.insert(columns.end(), metric_columns().begin(), metric_columns().end());
  return columns;
}

std::string summary_csv(const SummaryTable& table) {
  std::string out = csv_record(summary_columns(table.parameters));
  for (const SummaryRow& row : table.rows) {
    out += fmt::format("{},{},{}", row.run, row.hash, row.status);
    for (const std::string& value : row.values) {
      out += ',';
      out += csv_cell(value);
    }
    for (std::size_t m = 0; m < metric_columns().size(); ++m) {
      out += ',';
      if (!row.metrics.empty()) out += io::csv_number(row.metrics[m]);
    }
    out += '\n';
  }
  return out;
}

SummaryTable parse_summary_csv(std::string_view text, std::string_view source_name,
                               const std::vector<std::string>& parameters) {
  std::vector<std::size_t> lines;
  const auto records = split_csv(text, source_name, lines);
  const std::vector<std::string> expected = summary_columns(parameters);
  if (records.empty() || records.front() != expected) {
    throw ResultFileError(fmt::format(
        "{}:1: the header is not that of this sweep's summary (expected {} columns: {}, ...)",
        source_name, expected.size(),
        fmt::join(expected.begin(),
                  expected.begin() + static_cast<std::ptrdiff_t>(kFixedColumns + parameters.size()),
                  ",")));
  }
  SummaryTable table;
  table.parameters = parameters;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& cells = records[r];
    const auto refuse = [&](std::string_view message) {
      throw ResultFileError(fmt::format("{}:{}: {}", source_name, lines[r], message));
    };
    if (cells.size() != expected.size()) {
      refuse(fmt::format("{} cells, expected {}", cells.size(), expected.size()));
    }
    SummaryRow row;
    if (!parse_whole(cells[0], row.run)) refuse(fmt::format("run '{}' is not a number", cells[0]));
    row.hash = cells[1];
    row.status = cells[2];
    if (row.hash.size() != kHashLength ||
        row.hash.find_first_not_of("0123456789abcdef") != std::string::npos) {
      refuse(fmt::format("hash '{}' is not {} hex digits", row.hash, kHashLength));
    }
    if (row.status != kStatusCompleted && row.status != kStatusDiverged &&
        row.status != kStatusError) {
      refuse(fmt::format("unknown status '{}'", row.status));
    }
    row.values.assign(
        cells.begin() + kFixedColumns,
        cells.begin() + static_cast<std::ptrdiff_t>(kFixedColumns + parameters.size()));
    const std::size_t first_metric = kFixedColumns + parameters.size();
    for (std::size_t c = first_metric; c < cells.size() && row.status != kStatusError; ++c) {
      double value = 0.0;
      if (!parse_whole(cells[c], value)) {
        refuse(fmt::format("{} = '{}' is not a number", expected[c], cells[c]));
      }
      row.metrics.push_back(value);
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

TableColumn value_column(std::string name, std::vector<std::string> texts) {
  std::vector<double> numbers;
  for (const std::string& text : texts) {
    double value = 0.0;
    if (!parse_whole(text, value)) return {std::move(name), std::move(texts)};
    numbers.push_back(value);
  }
  return {std::move(name), std::move(numbers)};
}

std::string csv_record(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += ',';
    out += csv_cell(cells[i]);
  }
  return out + '\n';
}

void write_table_h5(const std::filesystem::path& path, std::string_view format,
                    std::string_view dataset, const std::vector<TableColumn>& columns) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures are reported as exceptions
  const fs::path temporary = temporary_beside(path);
  try {
    write_h5(temporary, format, dataset, columns);
  } catch (const std::runtime_error& error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw ResultFileError(
        fmt::format("cannot write '{}': HDF5 {} failed", path.string(), error.what()));
  }
  rename_into_place(temporary, path);
}

void write_summary_h5(const std::filesystem::path& path, const SummaryTable& table) {
  std::vector<std::int64_t> runs;
  std::vector<std::string> hashes;
  std::vector<std::string> statuses;
  for (const SummaryRow& row : table.rows) {
    runs.push_back(static_cast<std::int64_t>(row.run));
    hashes.push_back(row.hash);
    statuses.push_back(row.status);
  }
  std::vector<TableColumn> columns = {
      {"run", std::move(runs)}, {"hash", std::move(hashes)}, {"status", std::move(statuses)}};
  for (std::size_t p = 0; p < table.parameters.size(); ++p) {
    std::vector<std::string> values;
    for (const SummaryRow& row : table.rows) values.push_back(row.values[p]);
    columns.push_back(value_column(table.parameters[p], std::move(values)));
  }
  for (std::size_t m = 0; m < metric_columns().size(); ++m) {
    std::vector<double> values;
    for (const SummaryRow& row : table.rows) {
      values.push_back(row.metrics.empty() ? std::numeric_limits<double>::quiet_NaN()
                                           : row.metrics[m]);
    }
    columns.push_back({metric_columns()[m], std::move(values)});
  }
  write_table_h5(path, "quadsim-sweep-summary", "summary", columns);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  const fs::path temporary = temporary_beside(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw ResultFileError(fmt::format("cannot write '{}'", path.string()));
    }
  }
  rename_into_place(temporary, path);
}

}  // namespace quadsim::sweep
