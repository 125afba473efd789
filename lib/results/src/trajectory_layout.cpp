#include "trajectory_layout.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>

#include "hdf5_support.hpp"

namespace quadsim::io {
namespace detail {

namespace {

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
static_assert(offsetof(Sample, applied_control) + sizeof(Sample::applied_control) == sizeof(Sample),
              "Sample's doubles must run without padding to its end");

ColumnText rotor_columns() {
  return {"w1,w2,w3,w4", "rad/s,rad/s,rad/s,rad/s"};
}

ColumnText applied_control_columns() {
  return {"U1,U2,U3,U4", "N,N m,N m,N m"};
}

/// Index in a buffered row of the Sample member at byte offset `member_offset`.
constexpr std::size_t row_index(std::size_t member_offset) {
  return (member_offset - offsetof(Sample, time)) / sizeof(double);
}

}  // namespace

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
      {"lumped_disturbance", 2, kChannels, row_index(offsetof(Sample, lumped_disturbance)),
       channel_columns(2)},
      {"measurement", 2, kChannels, row_index(offsetof(Sample, measurement)), channel_columns(0),
       FieldPresence::sensors},
      {"rotor_speed", 2, 4, row_index(offsetof(Sample, rotor_speed)), rotor_columns(),
       FieldPresence::rotors},
      {"applied_control", 2, 4, row_index(offsetof(Sample, applied_control)),
       applied_control_columns(), FieldPresence::rotors},
  };
  return fields;
}

std::vector<TrajectoryField> stored_trajectory_fields(const Scenario& scenario) {
  std::vector<TrajectoryField> stored;
  for (const TrajectoryField& field : trajectory_fields()) {
    const bool wanted = field.presence == FieldPresence::always ||
                        (field.presence == FieldPresence::sensors && scenario.sensors.active()) ||
                        (field.presence == FieldPresence::rotors && scenario.rotors());
    if (wanted) stored.push_back(field);
  }
  return stored;
}

std::vector<H5::DataSet> create_trajectory_datasets(H5::Group& group,
                                                    const std::vector<TrajectoryField>& fields,
                                                    hsize_t rows, hsize_t chunk_rows) {
  // One creation property list and type for all: only the chunk's shape differs
  // (each list and type costs HDF5 a property-list copy).
  H5::DSetCreatPropList creation;
  // In this order, which is the order the writer applies them in (and the
  // checksum policy of hdf5_support.hpp): Fletcher32 covers the deflated bytes.
  creation.setShuffle();
  creation.setDeflate(kDeflateLevel);
  creation.setFletcher32();
  const H5::DataType type = copy_of(H5T_IEEE_F64LE);
  std::vector<H5::DataSet> datasets;
  for (const TrajectoryField& field : fields) {
    const std::array<hsize_t, 2> initial_size = {rows, field.width};
    const std::array<hsize_t, 2> maximum_size = {H5S_UNLIMITED, field.width};
    const std::array<hsize_t, 2> chunk_size = {chunk_rows, field.width};
    creation.setChunk(field.rank, chunk_size.data());
    H5::DataSet dataset = group.createDataSet(
        field.name, type, H5::DataSpace(field.rank, initial_size.data(), maximum_size.data()),
        creation);
    if (!field.columns.names.empty()) write_attribute(dataset, "columns", field.columns.names);
    write_attribute(dataset, "units", field.columns.units);
    datasets.push_back(std::move(dataset));
  }
  return datasets;
}

}  // namespace detail

std::size_t trajectory_chunk_rows(long long rows) {
  using namespace detail;
  const auto wanted = static_cast<hsize_t>(std::max(1LL, rows));
  const hsize_t height =
      std::clamp((wanted + kTargetChunks - 1) / kTargetChunks, kMinChunkRows, kMaxChunkRows);
  const hsize_t chunks = (wanted + height - 1) / height;
  return static_cast<std::size_t>((wanted + chunks - 1) / chunks);
}

}  // namespace quadsim::io
