// The /trajectory datasets of a result (SPEC §9): which Sample members each holds,
// their column names and units, and how they are chunked. Internal to quadsim_results.
#pragma once

#include <H5Cpp.h>

#include <cstddef>
#include <string>
#include <vector>

#include "quadsim/io/result_file.hpp"

namespace quadsim::io::detail {

// Chunk heights (trajectory_chunk_rows). A chunk is also what the writer
// buffers and hands to its worker at a time, and what is left to compress when
// the simulation ends. Short runs want small chunks, so that this tail is small
// and the buffers take few fresh pages: case 3 at --every 10 (15001 rows) took
// about 85, 65, 67 and 68 ms with 256, 512, 1024 and 2048 rows. Long runs want
// larger ones, whose code tables and HDF5 writes cost less a row: --every 1
// (150001 rows) took 266, 180 and 170 ms with 512, 2048 and 4096 rows (hyperfine,
// scripts/bench.sh's machine). 2048 keeps a 150 s run's peak RSS within 5 MiB of
// a 15 s run's.
inline constexpr hsize_t kMinChunkRows = 512;
inline constexpr hsize_t kMaxChunkRows = 2048;
inline constexpr hsize_t kTargetChunks = 32;

/// The level the datasets' deflate filter records; decoders ignore it, and the
/// chunks are compressed by deflate_planes (plane_deflate.hpp).
inline constexpr int kDeflateLevel = 1;

struct ColumnText {
  std::string names;
  std::string units;
};


/// One /trajectory dataset: where its columns are in a buffered row, and how it
/// is labelled. `time` is 1-D (rank 1, no `columns`); the others are [n x width].
/// When a dataset is stored: always, or only when the scenario makes it meaningful.
enum class FieldPresence { always, sensors, rotors };

struct TrajectoryField {
  std::string name;
  int rank;
  hsize_t width;
  std::size_t first_value;  // row_index of its first column
  ColumnText columns;
  FieldPresence presence = FieldPresence::always;
};

/// The datasets in the order of their columns in a buffered row.
const std::vector<TrajectoryField>& trajectory_fields();

/// The datasets a result of `scenario` stores: /trajectory/measurement with a
/// sensor value non-zero (SPEC §12.3), rotor_speed and applied_control with rotors.
std::vector<TrajectoryField> stored_trajectory_fields(const Scenario& scenario);

/// Creates the datasets of `fields` in order, each `rows` long (extendible),
/// chunked `chunk_rows` high, with the shuffle, deflate and Fletcher32 filters
/// declared and its `columns` and `units`.
std::vector<H5::DataSet> create_trajectory_datasets(H5::Group& group,
                                                    const std::vector<TrajectoryField>& fields,
                                                    hsize_t rows, hsize_t chunk_rows);

}  // namespace quadsim::io::detail
