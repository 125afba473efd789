// HDF5 result files, layout version 1 (SPEC §9).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "quadsim/core/simulation.hpp"

namespace quadsim::io {

inline constexpr int kResultFormatVersion = 1;

/// Values in one /trajectory row: every Sample field but the step number, as
/// doubles (SPEC §9: time, state, reference, ..., sliding_surface, then the §12-13
/// datasets lumped_disturbance, measurement, rotor_speed, applied_control; 87 in all).
inline constexpr std::size_t kTrajectoryRowValues =
    (sizeof(Sample) - offsetof(Sample, time)) / sizeof(double);
static_assert(kTrajectoryRowValues == 87);

/// Rows of each /trajectory chunk for a run that stores `rows` rows: about 32
/// chunks of 512 to 2048 rows, all of one height so that the last one is nearly
/// full (15001 rows: 30 chunks of 501; 150001 rows: 74 of 2028).
std::size_t trajectory_chunk_rows(long long rows);

/// A file could not be written or read (exit code 4), or is not a quadsim result.
class ResultFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Moves the finished file `from` onto `to` in one atomic step, as rename(2)
/// does. An existing `to` is swapped out (renameat2 RENAME_EXCHANGE) and then
/// removed, because ext4 makes a rename over an existing file first start
/// writing the new file's data out (auto_da_alloc): 0.7-5 ms on this project's
/// machine, for every run that replaces an earlier result. The data
/// reaches the disk later, like that of a new file.
void replace_file(const std::filesystem::path& from, const std::filesystem::path& to,
                  std::error_code& error);

/// CPUs this process may run on (its affinity mask, as Slurm and taskset set
/// it; the hardware's count where the mask cannot be read): the most threads
/// that compress trajectories, and a sweep's default -j (sweep::available_cpus).
unsigned available_cpus();

/// Streams decimated samples into /trajectory in chunks (memory does not grow with
/// the run), then writes /metrics and the root attributes. Everything goes to a
/// temporary file in the destination folder, renamed over `path` by finish();
/// if finish() is never reached the temporary file is removed, so an existing
/// result at `path` is never left half-written.
class ResultWriter final : public Recorder {
 public:
  /// `scenario_yaml` is the resolved scenario text (io::to_yaml).
  /// `trajectory` false omits /trajectory (record() must then not be called).
  ResultWriter(const std::filesystem::path& path, const Scenario& scenario,
               const std::string& scenario_yaml, bool trajectory);
  ~ResultWriter() override;
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  void record(const Sample& sample) override;

  /// Writes metrics and status attributes, closes and renames into place.
  void finish(const RunResult& result);

  /// The temporary file currently being written (for signal handlers to unlink).
  [[nodiscard]] const std::filesystem::path& temporary_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What `quadsim metrics` and `quadsim check` need from a result.
struct StoredResult {
  int format_version = 0;
  std::string quadsim_version;
  std::string scenario_name;
  std::string scenario_yaml;
  std::string status;         // "completed" | "diverged" | "interrupted"
  std::string status_detail;
  double dt = 0.0;
  double duration = 0.0;
  std::string integrator;
  long long steps = 0;
  MetricTables metrics;
};

/// Reads the root attributes and /metrics. Throws ResultFileError with a clear
/// message when the file is missing, not HDF5, not a quadsim result, truncated,
/// or of a newer format_version.
StoredResult read_result(const std::filesystem::path& path);

/// One /trajectory dataset read back whole, with its storage layout (for tests and
/// small tools; long runs are better read in slices, e.g. with h5py).
struct StoredDataset {
  std::size_t rows = 0;
  std::size_t columns = 0;     // 1 for the 1-D `time`
  std::vector<double> values;  // row-major, rows x columns
  std::string column_names;    // the `columns` attribute; empty for `time`
  std::string units;           // the `units` attribute
  bool extendible = false;     // unlimited number of rows
  std::size_t chunk_rows = 0;  // 0 when not chunked
  bool shuffle = false;
  int deflate_level = -1;      // -1 when not deflate-compressed
  bool fletcher32 = false;     // each chunk carries HDF5's Fletcher32 checksum
};

/// Reads /trajectory/<name> (e.g. "state") of a result that read_result accepts.
/// Throws ResultFileError when the file has no such dataset (for instance when it
/// was written without a trajectory).
StoredDataset read_trajectory_dataset(const std::filesystem::path& path, std::string_view name);

}  // namespace quadsim::io
