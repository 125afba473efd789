// HDF5 result files, layout version 1 (SPEC §9), written under a temporary name
// and renamed into place (SPEC §8).
#include "quadsim/io/result_file.hpp"

#include "quadsim/io/metric_fields.hpp"
#include "quadsim/io/plane_deflate.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <thread>
#include <span>
#include <system_error>
#include <utility>

namespace quadsim::io {

namespace {

namespace fs = std::filesystem;

inline constexpr std::string_view kFormatName = "quadsim-result";
// Chunk heights (trajectory_chunk_rows). A chunk is also what the writer
// buffers and hands to its worker at a time, and what is left to compress when
// the simulation ends. Short runs want small chunks, so that this tail is small
// and the buffers take few fresh pages: case 3 at --every 10 (15001 rows) took
// about 85, 65, 67 and 68 ms with 256, 512, 1024 and 2048 rows. Long runs want
// larger ones, whose code tables and HDF5 writes cost less a row: --every 1
// (150001 rows) took 266, 180 and 170 ms with 512, 2048 and 4096 rows (hyperfine,
// scripts/bench.sh's machine). 2048 keeps a 150 s run's peak RSS within 5 MiB of
// a 15 s run's (issue 3).
inline constexpr hsize_t kMinChunkRows = 512;
inline constexpr hsize_t kMaxChunkRows = 2048;
inline constexpr hsize_t kTargetChunks = 32;

/// The level the datasets' deflate filter records; decoders ignore it, and the
/// chunks are compressed by deflate_planes (plane_deflate.hpp).
inline constexpr int kDeflateLevel = 1;

/// Width of the fixed-length name field (`channel`, `input`) of the /metrics rows.
inline constexpr std::size_t kNameLength = 16;

inline constexpr std::array<EnumName<RunStatus>, 3> kRunStatusNames{
    {{RunStatus::completed, "completed"},
     {RunStatus::diverged, "diverged"},
     {RunStatus::interrupted, "interrupted"}}};

std::string quoted(const fs::path& path) { return fmt::format("'{}'", path.string()); }

// ---------------------------------------------------------------------------
// HDF5 errors

/// The innermost entry of HDF5's error stack (e.g. "truncated file: eof = 4096,
/// ..."), which says more than the C++ wrapper's "H5Fopen failed".
std::string innermost_hdf5_message() {
  std::string message;
  const H5E_walk2_t keep_first = [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
    if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(out) = error->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_first, &message);
  return message;
}

std::string describe(const H5::Exception& error) {
  std::string detail = innermost_hdf5_message();
  return detail.empty() ? error.getDetailMsg() : detail;
}

/// Runs `action`, turning HDF5 exceptions into ResultFileError("cannot <verb>
/// results file '<path>': <reason>").
template <class Action>
decltype(auto) translating_hdf5_errors(const fs::path& path, std::string_view verb,
                                       Action&& action) {
  try {
    return std::forward<Action>(action)();
  } catch (const H5::Exception& error) {
    throw ResultFileError(
        fmt::format("cannot {} results file {}: {}", verb, quoted(path), describe(error)));
  }
}

// ---------------------------------------------------------------------------
// Strings and attributes

/// UTF-8 strings: variable length (read by h5py as str) unless `length` is given.
H5::StrType utf8_string_type(std::size_t length = H5T_VARIABLE) {
  H5::StrType type(H5::PredType::C_S1, length);
  type.setCset(H5T_CSET_UTF8);
  if (length != H5T_VARIABLE) type.setStrpad(H5T_STR_NULLPAD);  // numpy's 'S<n>'
  return type;
}

void write_attribute(H5::H5Object& object, const char* name, std::string_view value) {
  const H5::StrType type = utf8_string_type();
  object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, std::string(value));
}

template <class Number>
void write_attribute(H5::H5Object& object, const char* name, const H5::PredType& file_type,
                     const H5::PredType& memory_type, Number value) {
  object.createAttribute(name, file_type, H5::DataSpace(H5S_SCALAR)).write(memory_type, &value);
}

std::string read_string_attribute(const H5::H5Object& object, const char* name) {
  const H5::Attribute attribute = object.openAttribute(name);
  std::string value;
  attribute.read(attribute.getStrType(), value);
  return value;
}

template <class Number>
Number read_number_attribute(const H5::H5Object& object, const char* name,
                             const H5::PredType& memory_type) {
  Number value{};
  object.openAttribute(name).read(memory_type, &value);
  return value;
}

// ---------------------------------------------------------------------------
// /trajectory columns and units (SPEC §9)

std::string joined(const std::vector<std::string>& parts) {
  std::string text;
  for (const std::string& part : parts) {
    if (!text.empty()) text += ',';
    text += part;
  }
  return text;
}

/// Unit of the `derivative`-th time derivative of channel `channel`'s q.
std::string channel_unit(std::size_t channel, int derivative) {
  const bool angle = channel <= static_cast<std::size_t>(Channel::psi);
  static constexpr std::array<std::string_view, 3> kPerTime = {"", "/s", "/s^2"};
  return std::string(angle ? "rad" : "m") + std::string(kPerTime.at(derivative));
}

struct ColumnText {
  std::string names;
  std::string units;
};

/// q and its derivatives up to `highest` per channel, derivatives named with a
/// "d" prefix each: highest 1 is the state layout, 2 the reference r, dr, ddr.
ColumnText derivative_columns(int highest) {
  std::vector<std::string> names, units;
  for (std::size_t channel = 0; channel < kChannels; ++channel) {
    std::string prefix;
    for (int derivative = 0; derivative <= highest; ++derivative, prefix += 'd') {
      names.push_back(prefix + std::string(kChannelNames[channel]));
      units.push_back(channel_unit(channel, derivative));
    }
  }
  return {joined(names), joined(units)};
}

/// One column per channel, named as the channel, in units of q's `derivative`-th
/// derivative (disturbances are accelerations, sliding surfaces rates).
ColumnText channel_columns(int derivative) {
  std::vector<std::string> names, units;
  for (std::size_t channel = 0; channel < kChannels; ++channel) {
    names.emplace_back(kChannelNames[channel]);
    units.push_back(channel_unit(channel, derivative));
  }
  return {joined(names), joined(units)};
}

ColumnText control_columns() {
  // U2..U4 are scaled by the arm length l as in the paper (b1 = l / Ix, SPEC §2),
  // so they are written as N m like true torques.
  static constexpr std::array<std::string_view, kInputs> kInputUnits = {"N",   "N m", "N m",
                                                                        "N m", "1",   "1"};
  std::vector<std::string> names, units;
  for (std::size_t input = 0; input < kInputs; ++input) {
    names.emplace_back(kInputNames[input]);
    units.emplace_back(kInputUnits[input]);
  }
  return {joined(names), joined(units)};
}

// The writer buffers a trajectory row as the Sample's kTrajectoryRowValues
// doubles from `time` on, which must be contiguous, the datasets in order.
static_assert(offsetof(Sample, sliding_surface) + sizeof(Sample::sliding_surface) == sizeof(Sample),
              "Sample's doubles must run without padding to its end");

/// Index in a buffered row of the Sample member at byte offset `member_offset`.
constexpr std::size_t row_index(std::size_t member_offset) {
  return (member_offset - offsetof(Sample, time)) / sizeof(double);
}

/// One /trajectory dataset: where its columns are in a buffered row, and how it
/// is labelled. `time` is 1-D (rank 1, no `columns`); the others are [n x width].
struct TrajectoryField {
  std::string name;
  int rank;
  hsize_t width;
  std::size_t first_value;  // row_index of its first column
  ColumnText columns;
};

const std::vector<TrajectoryField>& trajectory_fields() {
  static const std::vector<TrajectoryField> fields = {
      {"time", 1, 1, row_index(offsetof(Sample, time)), {"", "s"}},
      {"state", 2, kPlantStates, row_index(offsetof(Sample, state)), derivative_columns(1)},
      {"reference", 2, 3 * kChannels, row_index(offsetof(Sample, reference)),
       derivative_columns(2)},
      {"estimate", 2, kPlantStates, row_index(offsetof(Sample, estimate)), derivative_columns(1)},
      {"disturbance", 2, kChannels, row_index(offsetof(Sample, disturbance)),
       channel_columns(2)},
      {"disturbance_estimate", 2, kChannels, row_index(offsetof(Sample, disturbance_estimate)),
       channel_columns(2)},
      {"control", 2, kInputs, row_index(offsetof(Sample, control)), control_columns()},
      {"sliding_surface", 2, kChannels, row_index(offsetof(Sample, sliding_surface)),
       channel_columns(1)},
  };
  return fields;
}

H5::DataSet create_trajectory_dataset(H5::Group& group, const TrajectoryField& field,
                                      hsize_t rows, hsize_t chunk_rows) {
  const std::array<hsize_t, 2> initial_size = {rows, field.width};
  const std::array<hsize_t, 2> maximum_size = {H5S_UNLIMITED, field.width};
  const std::array<hsize_t, 2> chunk_size = {chunk_rows, field.width};
  H5::DSetCreatPropList creation;
  creation.setChunk(field.rank, chunk_size.data());
  creation.setShuffle();
  creation.setDeflate(kDeflateLevel);
  H5::DataSet dataset =
      group.createDataSet(field.name, H5::PredType::IEEE_F64LE,
                          H5::DataSpace(field.rank, initial_size.data(), maximum_size.data()),
                          creation);
  if (!field.columns.names.empty()) write_attribute(dataset, "columns", field.columns.names);
  write_attribute(dataset, "units", field.columns.units);
  return dataset;
}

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
H5::CompType metric_record_type(const char* name_field,
                                const std::array<MetricField<Metrics>, Fields>& fields) {
  using Record = MetricRecord<Fields>;
  static_assert(sizeof(Record) == kNameLength + Fields * sizeof(double));
  H5::CompType type(sizeof(Record));
  type.insertMember(name_field, offsetof(Record, name), utf8_string_type(kNameLength));
  for (std::size_t k = 0; k < Fields; ++k) {
    type.insertMember(std::string(fields[k].name), offsetof(Record, values) + k * sizeof(double),
                      H5::PredType::NATIVE_DOUBLE);
  }
  return type;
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
  const H5::CompType type = metric_record_type(name_field, fields);
  const hsize_t count = Rows;
  group.createDataSet(table, type, H5::DataSpace(1, &count)).write(records.data(), type);
}

void write_metrics(H5::H5File& file, const MetricTables& metrics) {
  H5::Group group = file.createGroup("metrics");
  write_table(group, "tracking", "channel", kTrackingFields, kChannelNames, metrics.tracking);
  write_table(group, "disturbance", "channel", kDisturbanceFields, kChannelNames,
              metrics.disturbance);
  write_table(group, "control", "input", kControlFields, kInputNames, metrics.control);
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
  metrics.control = read_table(group, "control", "input", kControlFields, kInputNames, path);
  return metrics;
}

// ---------------------------------------------------------------------------
// Opening for reading

/// Opens `path` read-only after checking that it is a quadsim result this build
/// can read: a readable HDF5 file, format "quadsim-result", format_version <= ours.
H5::H5File open_result(const fs::path& path) {
  H5::Exception::dontPrint();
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

void require_attribute(const H5::H5Object& object, const char* name, const fs::path& path) {
  if (!object.attrExists(name)) {
    throw ResultFileError(fmt::format("{} is corrupt: no '{}' attribute", quoted(path), name));
  }
}

/// Anonymous memory of its own pages, so that they can be faulted in ahead of
/// use by another thread (MADV_POPULATE_WRITE maps pages without touching what
/// they hold, so it may run while the owner writes them).
class PageBuffer {
 public:
  PageBuffer() = default;
  explicit PageBuffer(std::size_t bytes) : bytes_(std::max<std::size_t>(bytes, 1)) {
    void* memory = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (memory == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<double*>(memory);
  }
  PageBuffer(PageBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), bytes_(std::exchange(other.bytes_, 0)) {}
  PageBuffer& operator=(PageBuffer&& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(bytes_, other.bytes_);
    return *this;
  }
  ~PageBuffer() {
    if (data_ != nullptr) ::munmap(data_, bytes_);
  }

  double* get() const { return data_; }

  /// Faults every page in now; on kernels before 5.14, the pages fault on first use.
  void populate() const { ::madvise(data_, bytes_, MADV_POPULATE_WRITE); }

 private:
  double* data_ = nullptr;
  std::size_t bytes_ = 0;
};

/// Up to one chunk of trajectory rows, kTrajectoryRowValues doubles each.
struct TrajectoryBlock {
  PageBuffer rows;
  hsize_t count = 0;      // rows filled
  hsize_t first_row = 0;  // where its first row goes in the datasets
};

/// Filters full chunks itself (the shuffle and deflate filters the datasets
/// declare, SPEC §9) and stores them with H5Dwrite_chunk on a worker thread, so
/// that compression runs on the second core while the simulation goes on. Two
/// blocks alternate: the caller fills one while the worker writes the other.
/// HDF5 is only ever called by one thread at a time: the worker between
/// construction and finish(), the caller before and after.
/// The worker also creates the datasets, and fresh memory costs a page fault a
/// page (some 10 us on a virtual machine), so it first faults in both blocks, the
/// first while the caller starts filling it: the caller's simulation starts at once.
class BackgroundChunkWriter {
 public:
  /// Creates /trajectory in `file` with datasets `rows` long, in chunks of
  /// `chunk_rows`; a failure to create them is reported by the first hand-over or finish().
  BackgroundChunkWriter(H5::H5File& file, hsize_t rows, hsize_t chunk_rows)
      : file_(file), rows_(rows), chunk_rows_(chunk_rows) {
    for (TrajectoryBlock& block : blocks_) {
      block.rows = PageBuffer(chunk_rows_ * kTrajectoryRowValues * sizeof(double));
    }
    worker_ = std::thread([this] { run(); });
  }
  BackgroundChunkWriter(const BackgroundChunkWriter&) = delete;
  BackgroundChunkWriter& operator=(const BackgroundChunkWriter&) = delete;
  ~BackgroundChunkWriter() { stop(); }

  /// Appends one row; hands the block over when it holds a chunk.
  void add(const double* row) {
    TrajectoryBlock& block = blocks_[filling_];
    std::memcpy(block.rows.get() + block.count * kTrajectoryRowValues, row,
                kTrajectoryRowValues * sizeof(double));
    if (++block.count == chunk_rows_) submit();
  }

  /// Writes what is buffered, waits for the worker and ends it; a run that
  /// stopped early leaves the datasets as long as what it recorded.
  void finish() {
    const TrajectoryBlock& last = blocks_[filling_];
    const hsize_t rows = last.first_row + last.count;
    if (last.count > 0) submit();
    stop();
    throw_failure();
    if (rows != rows_) resize(rows);
  }

 private:
  /// Hands the filled block to the worker and starts the other one; waits while
  /// the worker is still on that one. Throws what the worker failed with.
  void submit() {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return !busy_ && pending_ == nullptr; });
    throw_failure();
    const hsize_t next_row = blocks_[filling_].first_row + blocks_[filling_].count;
    pending_ = &blocks_[filling_];
    filling_ ^= 1;
    blocks_[filling_].count = 0;
    blocks_[filling_].first_row = next_row;
    work_.notify_one();
  }

  void throw_failure() const {
    if (!failure_.empty()) throw ResultFileError(failure_);
  }

  void resize(hsize_t rows) {
    const auto& fields = trajectory_fields();
    for (std::size_t d = 0; d < datasets_.size(); ++d) {
      const std::array<hsize_t, 2> extent = {rows, fields[d].width};
      datasets_[d].extend(extent.data());
    }
    rows_ = rows;
  }

  void stop() {
    {
      std::unique_lock lock(mutex_);
      idle_.wait(lock, [&] { return !busy_ && pending_ == nullptr; });
      stopping_ = true;
    }
    work_.notify_one();
    if (worker_.joinable()) worker_.join();
  }

  /// Runs `action`, returning what it failed with ("" if nothing).
  template <class Action>
  static std::string failure_of(Action&& action) {
    try {
      action();
    } catch (const H5::Exception& error) {
      return describe(error);
    } catch (const std::exception& error) {
      return error.what();
    }
    return {};
  }

  void prepare() {
    for (const TrajectoryBlock& block : blocks_) block.rows.populate();
    H5::Group group = file_.createGroup("trajectory");
    std::size_t widest = 0;
    for (const TrajectoryField& field : trajectory_fields()) {
      datasets_.push_back(create_trajectory_dataset(group, field, rows_, chunk_rows_));
      widest = std::max<std::size_t>(widest, field.width);
    }
    const std::size_t chunk_values = chunk_rows_ * widest;
    gathered_.resize(chunk_values);
    shuffled_.resize(chunk_values * sizeof(double));
    compressed_.resize(deflate_planes_bound(shuffled_.size(), chunk_values));
  }

  void run() {
    // HDF5's error stack, and whether it prints, is per thread.
    H5::Exception::dontPrint();
    const std::string preparation_failure = failure_of([&] { prepare(); });
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
      failure_ = preparation_failure;
    }
    idle_.notify_all();
    for (;;) {
      TrajectoryBlock* block = nullptr;
      {
        std::unique_lock lock(mutex_);
        work_.wait(lock, [&] { return stopping_ || pending_ != nullptr; });
        if (pending_ == nullptr) return;
        block = pending_;
        pending_ = nullptr;
        busy_ = true;
      }
      // After a failure the blocks are only taken, so that the caller never waits.
      const std::string failure =
          preparation_failure.empty() ? failure_of([&] { write_block(*block); }) : std::string();
      {
        std::lock_guard lock(mutex_);
        busy_ = false;
        if (!failure.empty() && failure_.empty()) failure_ = failure;
      }
      idle_.notify_all();
    }
  }

  void write_block(const TrajectoryBlock& block) {
    const auto& fields = trajectory_fields();
    // More rows than the scenario said (only a caller other than simulate()).
    if (block.first_row + block.count > rows_) resize(block.first_row + block.count);
    for (std::size_t d = 0; d < datasets_.size(); ++d) {
      const std::size_t width = fields[d].width;
      for (std::size_t r = 0; r < block.count; ++r) {
        std::copy_n(block.rows.get() + r * kTrajectoryRowValues + fields[d].first_value, width,
                    gathered_.data() + r * width);
      }
      // An edge chunk is still a whole chunk to the filters: padded with zeros.
      const std::size_t elements = chunk_rows_ * width;
      const std::size_t bytes = elements * sizeof(double);
      shuffle_doubles(gathered_.data(), block.count * width, elements, shuffled_.data());
      const std::size_t compressed_size =
          deflate_planes(std::span(shuffled_.data(), bytes), elements, compressed_);
      const std::array<hsize_t, 2> offset = {block.first_row, 0};
      if (H5Dwrite_chunk(datasets_[d].getId(), H5P_DEFAULT, 0, offset.data(), compressed_size,
                         compressed_.data()) < 0) {
        throw ResultFileError(innermost_hdf5_message());
      }
    }
  }

  H5::H5File& file_;
  std::vector<H5::DataSet> datasets_;  // the worker's, from prepare() until it ends
  hsize_t rows_;                       // the datasets' extent
  hsize_t chunk_rows_;
  std::array<TrajectoryBlock, 2> blocks_;
  int filling_ = 0;

  std::mutex mutex_;
  std::condition_variable work_, idle_;
  TrajectoryBlock* pending_ = nullptr;
  bool busy_ = true;  // until the worker has its datasets and memory
  bool stopping_ = false;
  std::string failure_;  // the worker's first failure, reported by the caller

  // The worker's scratch, sized once for the widest chunk.
  std::vector<double> gathered_;  // one dataset's rows of a block, row-major
  std::vector<std::uint8_t> shuffled_, compressed_;

  std::thread worker_;  // last: started once everything above exists
};

fs::path temporary_path_for(const fs::path& destination) {
  return destination.parent_path() /
         fmt::format(".{}.tmp-{}", destination.filename().string(), ::getpid());
}

}  // namespace

// ---------------------------------------------------------------------------
// ResultWriter

std::size_t trajectory_chunk_rows(long long rows) {
  const auto wanted = static_cast<hsize_t>(std::max(1LL, rows));
  const hsize_t height =
      std::clamp((wanted + kTargetChunks - 1) / kTargetChunks, kMinChunkRows, kMaxChunkRows);
  const hsize_t chunks = (wanted + height - 1) / height;
  return static_cast<std::size_t>((wanted + chunks - 1) / chunks);
}

struct ResultWriter::Impl {
  fs::path destination;
  fs::path temporary;  // empty until created, and again once renamed or removed
  std::optional<H5::H5File> file;
  std::optional<BackgroundChunkWriter> trajectory;  // empty without a trajectory

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  /// Without finish(), the partial file is closed and removed (SPEC §8).
  ~Impl() {
    // A file whose close fails is left half-destroyed by HDF5 1.10, and closing
    // it again (~H5File, or H5close at exit) crashes. Emptying the doomed file
    // first gives the closing flush room on a full disk.
    if (!temporary.empty() && file) ::truncate(temporary.c_str(), 0);
    try {
      close();
    } catch (const H5::Exception&) {
      // Being discarded anyway; H5::Exception is no std::exception.
    } catch (const std::exception&) {
      // Being discarded anyway.
    }
    std::error_code ignored;
    if (!temporary.empty()) fs::remove(temporary, ignored);
  }

  /// The datasets are created as long as a full run makes them, so that chunks
  /// are written without extending them each time.
  void create_trajectory(long long expected_rows) {
    trajectory.emplace(*file, static_cast<hsize_t>(expected_rows),
                       static_cast<hsize_t>(trajectory_chunk_rows(expected_rows)));
  }

  /// Runs a trajectory hand-over; a failure of the worker (HDF5) names
  /// the destination like every other write error.
  template <class Action>
  void writing_trajectory(Action&& action) {
    try {
      action(*trajectory);
    } catch (const ResultFileError& error) {
      throw ResultFileError(
          fmt::format("cannot write results file {}: {}", quoted(destination), error.what()));
    }
  }

  void close() {
    trajectory.reset();
    if (file) {
      file->close();
      file.reset();
    }
  }
};

ResultWriter::ResultWriter(const fs::path& path, const Scenario& scenario,
                           const std::string& scenario_yaml, bool trajectory)
    : impl_(std::make_unique<Impl>()) {
  H5::Exception::dontPrint();
  Impl& impl = *impl_;
  impl.destination = path;
  std::error_code ignored;
  if (path.filename().empty()) {
    throw ResultFileError(
        fmt::format("cannot create results file {}: not a file name", quoted(path)));
  }
  if (fs::is_directory(path, ignored)) {
    throw ResultFileError(
        fmt::format("cannot create results file {}: {}", quoted(path), std::strerror(EISDIR)));
  }
  // Created with open(2) first so a missing or read-only folder gets errno's words.
  const fs::path temporary = temporary_path_for(path);
  const int descriptor = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (descriptor < 0) {
    throw ResultFileError(
        fmt::format("cannot create results file {}: {}", quoted(path), std::strerror(errno)));
  }
  ::close(descriptor);
  impl.temporary = temporary;

  translating_hdf5_errors(path, "create", [&] {
    // Closing the file closes every object still open in it.
    H5::FileAccPropList access;
    access.setFcloseDegree(H5F_CLOSE_STRONG);
    // Through the C API: the C++ constructor's unwinding clears the error stack
    // that says why (e.g. "No space left on device") before it can be read.
    const hid_t id = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.getId());
    if (id < 0) {
      throw ResultFileError(
          fmt::format("cannot create results file {}: {}", quoted(path), innermost_hdf5_message()));
    }
    impl.file.emplace(id);
    H5Idec_ref(id);  // the wrapper took its own reference
    H5::H5File& file = *impl.file;
    write_attribute(file, "format", kFormatName);
    write_attribute(file, "format_version", H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT,
                    kResultFormatVersion);
    write_attribute(file, "quadsim_version", QUADSIM_VERSION);
    write_attribute(file, "scenario_name", scenario.name);
    write_attribute(file, "scenario_yaml", scenario_yaml);
    write_attribute(file, "dt", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE,
                    scenario.simulation.dt);
    write_attribute(file, "duration", H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE,
                    scenario.simulation.duration);
    write_attribute(file, "integrator", name_of(kIntegratorNames, scenario.simulation.integrator));
    write_attribute(file, "steps", H5::PredType::STD_I64LE, H5::PredType::NATIVE_LLONG,
                    scenario.steps());
    if (trajectory) impl.create_trajectory(scenario.trajectory_rows());
  });
}

ResultWriter::~ResultWriter() = default;

void ResultWriter::record(const Sample& sample) {
  Impl& impl = *impl_;
  if (!impl.trajectory) {
    throw std::logic_error("ResultWriter::record: the writer was created without a trajectory");
  }
  impl.writing_trajectory([&](BackgroundChunkWriter& writer) { writer.add(&sample.time); });
}

void ResultWriter::finish(const RunResult& result) {
  Impl& impl = *impl_;
  if (!impl.file) throw std::logic_error("ResultWriter::finish called twice");
  if (impl.trajectory) {
    impl.writing_trajectory([](BackgroundChunkWriter& writer) { writer.finish(); });
  }
  translating_hdf5_errors(impl.destination, "write", [&] {
    write_metrics(*impl.file, result.metrics);
    write_attribute(*impl.file, "status", name_of(kRunStatusNames, result.status));
    write_attribute(*impl.file, "status_detail", result.status_detail);
    impl.file->flush(H5F_SCOPE_GLOBAL);
    impl.close();
  });
  std::error_code error;
  fs::rename(impl.temporary, impl.destination, error);
  if (error) {
    throw ResultFileError(fmt::format("cannot move {} onto results file {}: {}",
                                      quoted(impl.temporary), quoted(impl.destination),
                                      error.message()));
  }
  impl.temporary.clear();
}

const fs::path& ResultWriter::temporary_path() const { return impl_->temporary; }

// ---------------------------------------------------------------------------
// Reading

StoredResult read_result(const fs::path& path) {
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
      if (filter == H5Z_FILTER_DEFLATE && parameter_count > 0) {
        stored.deflate_level = static_cast<int>(parameters[0]);
      }
    }
    return stored;
  });
}

}  // namespace quadsim::io
