#include "quadsim/io/metrics_format.hpp"

#include "quadsim/io/metric_fields.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <functional>

namespace quadsim::io {

namespace {

/// Calls visit(table, row names, rows, fields) for the three tables, and the
/// actuator table of a run with rotors (SPEC §13.2).
template <class Tables, class Visit>
void for_each_table(Tables& tables, Visit&& visit) {
  visit(std::string_view("tracking"), kChannelNames, tables.tracking, kTrackingFields);
  visit(std::string_view("disturbance"), kChannelNames, tables.disturbance, kDisturbanceFields);
  visit(std::string_view("control"), kInputNames, tables.control, kControlFields);
  if (tables.has_actuators) {
    visit(std::string_view("actuators"), kRotorNames, tables.actuators, kActuatorFields);
  }
}

constexpr std::string_view kTableTitles[] = {
    "Tracking error e = r - q (ISE, IAE, ITAE, RMSE over [0, T])",
    "Disturbance reconstruction (FIT in %)",
    "Control effort (total variation = chattering index)",
    "Rotors (saturated time in s, speeds in rad/s)"};

}  // namespace

std::string table_number(double value) {
  if (std::isnan(value)) return "n/a";
  return fmt::format("{:.6g}", value);
}

/// Through std::to_chars, which follows printf's rules: the same text as
/// fmt's "{:.17g}" (compared on 45 M doubles, random bit patterns and decimal
/// values), in about half the time. A sweep's summary.csv holds one a metric
/// and run: 64 rows of case 3 took 10.0 M instructions through fmt.
std::string g17(double value) {
  std::array<char, 32> text;  // "-1.2345678901234567e-308" at most
  const auto end = std::to_chars(text.data(), text.data() + text.size(), value,
                                 std::chars_format::general, 17).ptr;
  return {text.data(), end};
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  return g17(value);
}

std::optional<TableFormat> parse_table_format(std::string_view name) {
  if (name == "table") return TableFormat::table;
  if (name == "csv") return TableFormat::csv;
  if (name == "json") return TableFormat::json;
  return std::nullopt;
}

std::string csv_number(double value) {
  if (std::isnan(value)) return "nan";
  return g17(value);
}

std::vector<MetricRow> metric_rows(const MetricTables& tables) {
  std::vector<MetricRow> rows;
  for_each_table(tables, [&](std::string_view table, const auto& names, const auto& entries,
                             const auto& fields) {
    for (std::size_t i = 0; i < entries.size(); ++i) {
      for (const auto& field : fields) {
        rows.push_back({std::string(table), std::string(names[i]), std::string(field.name),
                        entries[i].*field.member});
      }
    }
  });
  return rows;
}

MetricTables tables_from_rows(const std::vector<MetricRow>& rows) {
  MetricTables tables;
  tables.has_actuators = std::any_of(rows.begin(), rows.end(),
                                     [](const MetricRow& row) { return row.table == "actuators"; });
  for_each_table(tables, [&](std::string_view table, const auto& names, auto& entries,
                             const auto& fields) {
    for (const MetricRow& row : rows) {
      if (row.table != table) continue;
      for (std::size_t i = 0; i < entries.size(); ++i) {
        if (row.name != names[i]) continue;
        for (const auto& field : fields) {
          if (row.metric == field.name) entries[i].*field.member = row.value;
        }
      }
    }
  });
  return tables;
}

std::string format_metrics(const MetricTables& tables, TableFormat format) {
  std::string out;
  switch (format) {
    case TableFormat::csv:
      out = "table,name,metric,value\n";
      for (const MetricRow& row : metric_rows(tables)) {
        out += fmt::format("{},{},{},{}\n", row.table, row.name, row.metric, csv_number(row.value));
      }
      return out;
    case TableFormat::json: {
      // {"tracking": {"phi": {"ISE": ..., ...}, ...}, ...}
      out.assign(1, '{');
      std::string_view table_separator;
      for_each_table(tables, [&](std::string_view table, const auto& names,
                                 const auto& entries, const auto& fields) {
        out += fmt::format("{}\n  \"{}\": {{", table_separator, table);
        table_separator = ",";
        for (std::size_t i = 0; i < entries.size(); ++i) {
          out += fmt::format("{}\n    \"{}\": {{", i == 0 ? "" : ",", names[i]);
          std::string_view field_separator;
          for (const auto& field : fields) {
            out += fmt::format("{}\"{}\": {}", field_separator, field.name,
                               json_number(entries[i].*field.member));
            field_separator = ", ";
          }
          out += "}";
        }
        out += "\n  }";
      });
      out += "\n}\n";
      return out;
    }
    case TableFormat::table: {
      int title = 0;
      for_each_table(tables, [&](std::string_view, const auto& names, const auto& entries,
                                 const auto& fields) {
        if (title > 0) out += "\n";
        out += fmt::format("{}\n{:<8}", kTableTitles[title++], "");
        for (const auto& field : fields) out += fmt::format(" {:>15}", field.name);
        out += "\n";
        for (std::size_t i = 0; i < entries.size(); ++i) {
          out += fmt::format("{:<8}", names[i]);
          for (const auto& field : fields) {
            out += fmt::format(" {:>15}", table_number(entries[i].*field.member));
          }
          out += "\n";
        }
      });
      return out;
    }
  }
  return out;
}

}  // namespace quadsim::io
