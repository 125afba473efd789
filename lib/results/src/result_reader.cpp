// Reading HDF5 result files (SPEC §9): the root attributes, /metrics and single
// /trajectory datasets, refusing what is not a readable quadsim result.
#include <H5Cpp.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "hdf5_support.hpp"
#include "metric_tables.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::io {

namespace {

using namespace detail;

// ---------------------------------------------------------------------------
// Opening for reading

/// Opens `path` read-only after checking that it is a quadsim result this build
/// can read: a readable HDF5 file, format "quadsim-result", format_version <= ours.
H5::H5File open_result(const fs::path& path) {
  const int descriptor = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (descriptor < 0) {
    throw ResultFileError(
        fmt::format("cannot read results file {}: {}", quoted(path), std::strerror(errno)));
  }
  ::close(descriptor);
  std::error_code ignored;
  if (fs::is_directory(path, ignored)) {
    throw ResultFileError(
        fmt::format("cannot read results file {}: {}", quoted(path), std::strerror(EISDIR)));
  }
  bool is_hdf5 = false;
  try {
    is_hdf5 = H5::H5File::isHdf5(path.string());
  } catch (const H5::Exception&) {
    // A file HDF5 cannot even probe is not one it can read.
  }
  if (!is_hdf5) throw ResultFileError(fmt::format("{} is not an HDF5 file", quoted(path)));

  H5::H5File file;
  try {
    last_hdf5_failure.clear();
    file.openFile(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception& error) {
    throw ResultFileError(fmt::format("cannot read results file {}: truncated or corrupt ({})",
                                      quoted(path), describe(error)));
  }
  return translating_hdf5_errors(path, "read", [&] {
    if (!file.attrExists("format")) {
      throw ResultFileError(
          fmt::format("{} is not a quadsim result (no 'format' attribute)", quoted(path)));
    }
    const std::string format = read_string_attribute(file, "format");
    if (format != kFormatName) {
      throw ResultFileError(fmt::format("{} is not a quadsim result (format is '{}', not '{}')",
                                        quoted(path), format, kFormatName));
    }
    if (!file.attrExists("format_version")) {
      throw ResultFileError(fmt::format("{} is corrupt: no 'format_version' attribute",
                                        quoted(path)));
    }
    const int version = read_number_attribute<int>(file, "format_version",
                                                   H5::PredType::NATIVE_INT);
    if (version > kResultFormatVersion) {
      throw ResultFileError(fmt::format(
          "{} was written by a newer quadsim (format_version {}; this build reads {})",
          quoted(path), version, kResultFormatVersion));
    }
    if (version < 1) {
      throw ResultFileError(
          fmt::format("{} is corrupt: invalid format_version {}", quoted(path), version));
    }
    return file;
  });
}

}  // namespace

// ---------------------------------------------------------------------------
// Reading

StoredResult read_result(const fs::path& path) {
  const RecordingHdf5Failures recording;
  const H5::H5File file = open_result(path);
  return translating_hdf5_errors(path, "read", [&] {
    for (const char* name : {"quadsim_version", "scenario_name", "scenario_yaml", "status",
                             "status_detail", "dt", "duration", "integrator", "steps"}) {
      require_attribute(file, name, path);
    }
    StoredResult stored;
    stored.format_version =
        read_number_attribute<int>(file, "format_version", H5::PredType::NATIVE_INT);
    stored.quadsim_version = read_string_attribute(file, "quadsim_version");
    stored.scenario_name = read_string_attribute(file, "scenario_name");
    stored.scenario_yaml = read_string_attribute(file, "scenario_yaml");
    stored.status = read_string_attribute(file, "status");
    stored.status_detail = read_string_attribute(file, "status_detail");
    stored.dt = read_number_attribute<double>(file, "dt", H5::PredType::NATIVE_DOUBLE);
    stored.duration = read_number_attribute<double>(file, "duration", H5::PredType::NATIVE_DOUBLE);
    stored.integrator = read_string_attribute(file, "integrator");
    stored.steps = read_number_attribute<long long>(file, "steps", H5::PredType::NATIVE_LLONG);
    stored.metrics = read_metrics(file, path);
    return stored;
  });
}

StoredDataset read_trajectory_dataset(const fs::path& path, std::string_view name) {
  const RecordingHdf5Failures recording;
  const H5::H5File file = open_result(path);
  return translating_hdf5_errors(path, "read", [&] {
    if (!file.nameExists("trajectory")) {
      throw ResultFileError(
          fmt::format("{} has no /trajectory (written without a trajectory)", quoted(path)));
    }
    const H5::Group group = file.openGroup("trajectory");
    const std::string dataset_name(name);
    if (!group.nameExists(dataset_name)) {
      throw ResultFileError(fmt::format("{} has no /trajectory/{}", quoted(path), name));
    }
    const H5::DataSet dataset = group.openDataSet(dataset_name);
    const H5::DataSpace space = dataset.getSpace();
    const int rank = space.getSimpleExtentNdims();
    if (rank < 1 || rank > 2) {
      throw ResultFileError(fmt::format("{} is corrupt: /trajectory/{} has rank {}",
                                        quoted(path), name, rank));
    }
    std::array<hsize_t, 2> size = {0, 1};
    std::array<hsize_t, 2> maximum_size = {0, 1};
    space.getSimpleExtentDims(size.data(), maximum_size.data());

    StoredDataset stored;
    stored.rows = size[0];
    stored.columns = size[1];
    stored.extendible = maximum_size[0] == H5S_UNLIMITED;
    stored.values.resize(stored.rows * stored.columns);
    if (!stored.values.empty()) dataset.read(stored.values.data(), H5::PredType::NATIVE_DOUBLE);
    if (dataset.attrExists("columns")) stored.column_names = read_string_attribute(dataset, "columns");
    if (dataset.attrExists("units")) stored.units = read_string_attribute(dataset, "units");

    const H5::DSetCreatPropList creation = dataset.getCreatePlist();
    if (creation.getLayout() == H5D_CHUNKED) {
      std::array<hsize_t, 2> chunk = {0, 0};
      creation.getChunk(rank, chunk.data());
      stored.chunk_rows = chunk[0];
    }
    for (int i = 0; i < creation.getNfilters(); ++i) {
      unsigned flags = 0;
      unsigned config = 0;
      std::array<unsigned, 8> parameters{};
      std::size_t parameter_count = parameters.size();
      std::array<char, 64> filter_name{};
      const H5Z_filter_t filter = creation.getFilter(i, flags, parameter_count, parameters.data(),
                                                     filter_name.size(), filter_name.data(), config);
      if (filter == H5Z_FILTER_SHUFFLE) stored.shuffle = true;
      if (filter == H5Z_FILTER_FLETCHER32) stored.fletcher32 = true;
      if (filter == H5Z_FILTER_DEFLATE && parameter_count > 0) {
        stored.deflate_level = static_cast<int>(parameters[0]);
      }
    }
    return stored;
  });
}

}  // namespace quadsim::io
