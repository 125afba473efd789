#include "metric_tables.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "hdf5_support.hpp"
#include "quadsim/io/metric_fields.hpp"

namespace quadsim::io::detail {

/// Width of the fixed-length name field (`channel`, `input`) of the /metrics rows.
inline constexpr std::size_t kNameLength = 16;

namespace {

// ---------------------------------------------------------------------------
// /metrics compound tables (SPEC §9): a row is its name (16 bytes), then the
// table's fields (metric_fields.hpp) as doubles in order. There is no padding,
// so the memory layout is also the file layout.

using Name = std::array<char, kNameLength>;

template <std::size_t Fields>
struct MetricRecord {
  Name name;
  std::array<double, Fields> values;
};

Name to_name(std::string_view text) {
  Name name{};
  text.copy(name.data(), name.size());
  return name;
}

std::string_view from_name(const Name& name) {
  const auto end = std::find(name.begin(), name.end(), '\0');
  return {name.data(), static_cast<std::size_t>(end - name.begin())};
}

/// The compound type of a table with `fields`, its row names in `name_field`.
template <class Metrics, std::size_t Fields>
H5::CompType make_record_type(const char* name_field,
                              const std::array<MetricField<Metrics>, Fields>& fields) {
  using Record = MetricRecord<Fields>;
  static_assert(sizeof(Record) == kNameLength + Fields * sizeof(double));
  H5::CompType type(sizeof(Record));
  type.insertMember(name_field, offsetof(Record, name), utf8_string_type(kNameLength));
  for (std::size_t k = 0; k < Fields; ++k) {
    // As insertMember does, with the C id of the type (hdf5_support.hpp's copy_of).
    if (H5Tinsert(type.getId(), std::string(fields[k].name).c_str(),
                  offsetof(Record, values) + k * sizeof(double), H5T_NATIVE_DOUBLE) < 0) {
      throw H5::DataTypeIException("metric_record_type", "H5Tinsert failed");
    }
  }
  return type;
}

/// make_record_type's type, made once per table (per Metrics: each table type
/// has one name field) and kept for the process, as hdf5_support.hpp's property
/// lists are: building it took ~60 K instructions a table and file.
template <class Metrics, std::size_t Fields>
const H5::CompType& metric_record_type(const char* name_field,
                                       const std::array<MetricField<Metrics>, Fields>& fields) {
  // Never destroyed: H5close frees the type at exit, after which closing it would fail.
  static const H5::CompType* const type =
      new H5::CompType(make_record_type(name_field, fields));
  return *type;
}

/// One /metrics table: row i is named `names[i]` and holds `metrics[i]`.
template <class Metrics, std::size_t Fields, std::size_t Rows>
void write_table(H5::Group& group, const char* table, const char* name_field,
                 const std::array<MetricField<Metrics>, Fields>& fields,
                 const std::array<std::string_view, Rows>& names,
                 const std::array<Metrics, Rows>& metrics) {
  std::array<MetricRecord<Fields>, Rows> records{};
  for (std::size_t i = 0; i < Rows; ++i) {
    records[i].name = to_name(names[i]);
    for (std::size_t k = 0; k < Fields; ++k) records[i].values[k] = metrics[i].*fields[k].member;
  }
  const H5::CompType& type = metric_record_type(name_field, fields);
  const hsize_t count = Rows;
  create_checksummed_dataset(group, table, type, H5::DataSpace(1, &count))
      .write(records.data(), type);
}


/// Reads a table written by write_table, checking its length and that row i is
/// named `names[i]` (SPEC §9: rows in channel or input order).
template <class Metrics, std::size_t Fields, std::size_t Rows>
std::array<Metrics, Rows> read_table(const H5::Group& group, const char* table,
                                     const char* name_field,
                                     const std::array<MetricField<Metrics>, Fields>& fields,
                                     const std::array<std::string_view, Rows>& names,
                                     const fs::path& path) {
  if (!group.nameExists(table)) {
    throw ResultFileError(fmt::format("{} has no /metrics/{} (truncated or corrupt file)",
                                      quoted(path), table));
  }
  const H5::DataSet dataset = group.openDataSet(table);
  if (dataset.getSpace().getSimpleExtentNpoints() != static_cast<hssize_t>(Rows)) {
    throw ResultFileError(fmt::format("{} is corrupt: /metrics/{} has {} rows, expected {}",
                                      quoted(path), table,
                                      dataset.getSpace().getSimpleExtentNpoints(), Rows));
  }
  std::array<MetricRecord<Fields>, Rows> records{};
  dataset.read(records.data(), metric_record_type(name_field, fields));
  std::array<Metrics, Rows> metrics{};
  for (std::size_t i = 0; i < Rows; ++i) {
    const std::string_view row_name = from_name(records[i].name);
    if (row_name != names[i]) {
      throw ResultFileError(fmt::format("{} is corrupt: /metrics/{} row {} is '{}', expected '{}'",
                                        quoted(path), table, i, row_name, names[i]));
    }
    for (std::size_t k = 0; k < Fields; ++k) metrics[i].*fields[k].member = records[i].values[k];
  }
  return metrics;
}

}  // namespace

void write_metrics(H5::H5File& file, const MetricTables& metrics) {
  H5::Group group = file.createGroup("metrics");
  write_table(group, "tracking", "channel", kTrackingFields, kChannelNames, metrics.tracking);
  write_table(group, "disturbance", "channel", kDisturbanceFields, kChannelNames,
              metrics.disturbance);
  write_table(group, "control", "input", kControlFields, kInputNames, metrics.control);
  if (metrics.has_actuators) {
    write_table(group, "actuators", "rotor", kActuatorFields, kRotorNames, metrics.actuators);
  }
}

MetricTables read_metrics(const H5::H5File& file, const fs::path& path) {
  if (!file.nameExists("metrics")) {
    throw ResultFileError(
        fmt::format("{} has no /metrics (truncated or corrupt file)", quoted(path)));
  }
  const H5::Group group = file.openGroup("metrics");
  MetricTables metrics;
  metrics.tracking =
      read_table(group, "tracking", "channel", kTrackingFields, kChannelNames, path);
  metrics.disturbance =
      read_table(group, "disturbance", "channel", kDisturbanceFields, kChannelNames, path);
  // Results written before SPEC §13.7 have no lumped fields: those versions had no
  // model mismatch or rotors, so their lumped disturbance was d itself.
  const H5::CompType stored_type = group.openDataSet("disturbance").getCompType();
  if (H5Tget_member_index(stored_type.getId(), "FIT_lumped") < 0) {
    for (DisturbanceMetrics& row : metrics.disturbance) {
      row.FIT_lumped = row.FIT;
      row.RMSE_lumped = row.RMSE;
    }
  }
  metrics.control = read_table(group, "control", "input", kControlFields, kInputNames, path);
  metrics.has_actuators = group.nameExists("actuators");
  if (metrics.has_actuators) {
    metrics.actuators =
        read_table(group, "actuators", "rotor", kActuatorFields, kRotorNames, path);
  }
  return metrics;
}

}  // namespace quadsim::io::detail
