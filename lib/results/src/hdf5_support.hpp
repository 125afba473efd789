// HDF5 helpers shared by the result writer and reader (SPEC §9): error text,
// UTF-8 string types, scalar attributes, and the checksum policy. Internal to
// quadsim_results.
//
// Checksum policy: every byte a reader of a result interprets is under
// a checksum that HDF5 verifies whenever it reads it, so a corrupt file is
// refused and never read as numbers or followed as a pointer.
// - Metadata: files are created with libver bounds [1.10, 1.10]
//   (checksummed_file_access): superblock v3, object headers v2, new-style groups
//   and the extensible-array chunk index, each checksummed. 1.10 is the lowest
//   bound that checksums the chunk index too (with 1.8 it is a v1 B-tree).
// - Attributes: strings are fixed-length, as long as their text
//   (write_attribute), so they live in the checksummed object header; a
//   variable-length string would put the text in the global heap, which has no
//   checksum. The root keeps its attributes in the header whatever their number
//   (checksummed_file_creation). A text longer than kMaxHeaderText cannot be an
//   object-header message (64 KiB); HDF5 then stores it as a "huge" object of the
//   attribute heap, unchecksummed, so it gets a companion attribute
//   <name>_fletcher32 that read_string_attribute verifies.
// - Datasets: created through create_checksummed_dataset (compact, i.e. inside
//   the checksummed object header, up to kCompactDatasetBytes; else chunked with
//   the Fletcher32 filter), or, for /trajectory, with shuffle, deflate and
//   Fletcher32 declared (trajectory_layout.cpp), the writer appending each chunk's
//   checksum itself (fletcher32.hpp).
#pragma once

#include <H5Cpp.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "quadsim/io/fletcher32.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::io::detail {

namespace fs = std::filesystem;

inline constexpr std::string_view kFormatName = "quadsim-result";

inline std::string quoted(const fs::path& path) { return fmt::format("'{}'", path.string()); }

/// A copy of HDF5's predefined type `predefined` (H5T_IEEE_F64LE, ...) as a
/// wrapper object, as an H5::PredType constant holds one.
template <class Type = H5::DataType>
Type copy_of(hid_t predefined) {
  const hid_t copy = H5Tcopy(predefined);
  if (copy < 0) throw H5::DataTypeIException("copy_of", "H5Tcopy failed");
  Type type(copy);  // takes a reference of its own
  H5Tclose(copy);
  return type;
}

// ---------------------------------------------------------------------------
// HDF5 errors

/// The innermost entry of HDF5's error stack `stack` (e.g. "truncated file: eof =
/// 4096, ..."), which says more than the C++ wrapper's "H5Fopen failed".
inline std::string innermost_hdf5_message(hid_t stack = H5E_DEFAULT) {
  std::string message;
  const H5E_walk2_t keep_first = [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
    if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(out) = error->desc;
    return 0;
  };
  H5Ewalk2(stack, H5E_WALK_UPWARD, keep_first, &message);
  return message;
}

/// The innermost message of this thread's last failed HDF5 call, kept by
/// RecordingHdf5Failures: the C++ wrapper's objects call HDF5 as they are
/// destroyed while its exception unwinds, and each call clears the stack.
inline thread_local std::string last_hdf5_failure;

/// While it lives, HDF5's errors on this thread are not printed but their
/// innermost message is kept in last_hdf5_failure; then neither (as
/// H5::Exception::dontPrint). Not left installed: HDF5 also reports failures
/// while it shuts down at exit, when no API call may be made.
class RecordingHdf5Failures {
 public:
  RecordingHdf5Failures() {
    H5Eset_auto2(
        H5E_DEFAULT,
        [](hid_t stack, void*) -> herr_t {
          last_hdf5_failure = innermost_hdf5_message(stack);
          return 0;
        },
        nullptr);
  }
  ~RecordingHdf5Failures() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
  RecordingHdf5Failures(const RecordingHdf5Failures&) = delete;
  RecordingHdf5Failures& operator=(const RecordingHdf5Failures&) = delete;
};

inline std::string describe(const H5::Exception& error) {
  std::string detail = innermost_hdf5_message();
  if (detail.empty()) detail = last_hdf5_failure;
  return detail.empty() ? error.getDetailMsg() : detail;
}

/// Data that HDF5 read without complaint but that fails a check of ours (a
/// companion checksum); translating_hdf5_errors names the file.
class CorruptData : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `action`, turning HDF5 exceptions into ResultFileError("cannot <verb>
/// results file '<path>': <reason>").
template <class Action>
decltype(auto) translating_hdf5_errors(const fs::path& path, std::string_view verb,
                                       Action&& action) {
  last_hdf5_failure.clear();
  try {
    return std::forward<Action>(action)();
  } catch (const H5::Exception& error) {
    throw ResultFileError(
        fmt::format("cannot {} results file {}: {}", verb, quoted(path), describe(error)));
  } catch (const CorruptData& error) {
    throw ResultFileError(fmt::format("{} is corrupt: {}", quoted(path), error.what()));
  }
}

// ---------------------------------------------------------------------------
// The checksummed format (see the policy above)

/// Root attributes kept in the object header whatever their number (HDF5's
/// default moves a ninth one and all the others to the attribute heap).
inline constexpr unsigned kMaxHeaderAttributes = 256;

/// Longest attribute text stored in the object header: a header message is at
/// most 64 KiB, of which the attribute's name, type and space take some.
inline constexpr std::size_t kMaxHeaderText = 60000;

/// Largest dataset stored compact, inside its (checksummed) object header.
inline constexpr std::size_t kCompactDatasetBytes = 16 * 1024;

/// Chunks of larger datasets hold at most this many bytes.
inline constexpr std::size_t kChecksummedChunkBytes = 1 << 20;

// The property lists and the dataspace below are made once per process (a
// function's static: a failure throws, and the next call tries again) and never
// closed; H5close frees them at exit. An H5Pcreate copies every property of its
// class, some 40 K instructions, and a sweep creates a file a run. HDF5 (built
// thread-safe) serialises the threads that share them.

/// `id`, or throws `what` failed when it is negative.
inline hid_t checked_id(hid_t id, const char* what) {
  if (id < 0) throw H5::PropListIException(what, "HDF5 could not create it");
  return id;
}

/// A property list of class `list_class` that `set` configures (false where an
/// H5Pset call failed), or throws `what` failed.
inline hid_t property_list(hid_t list_class, const char* what, bool (*set)(hid_t)) {
  const hid_t id = checked_id(H5Pcreate(list_class), what);
  if (!set(id)) {
    H5Pclose(id);
    checked_id(-1, what);
  }
  return id;
}

/// File access for the writer: libver bounds [1.10, 1.10] (checksummed
/// metadata, and files that HDF5 1.10 and later read), closing the file
/// closes every object still open in it, and no flock(2): the writer's file is
/// a temporary of its own until it is renamed into place, which no other
/// process opens (a system call less a file).
inline hid_t checksummed_file_access() {
  static const hid_t access =
      property_list(H5P_FILE_ACCESS, "checksummed_file_access", [](hid_t id) {
        return H5Pset_libver_bounds(id, H5F_LIBVER_V110, H5F_LIBVER_V110) >= 0 &&
               H5Pset_fclose_degree(id, H5F_CLOSE_STRONG) >= 0 &&
               H5Pset_file_locking(id, false, true) >= 0;
      });
  return access;
}

/// File creation: the root keeps every attribute in its object header.
inline hid_t checksummed_file_creation() {
  static const hid_t creation =
      property_list(H5P_FILE_CREATE, "checksummed_file_creation", [](hid_t id) {
        return H5Pset_attr_phase_change(id, kMaxHeaderAttributes, kMaxHeaderAttributes) >= 0;
      });
  return creation;
}

/// Dataset creation of a compact dataset.
inline hid_t compact_dataset_creation() {
  static const hid_t creation =
      property_list(H5P_DATASET_CREATE, "compact_dataset_creation",
                    [](hid_t id) { return H5Pset_layout(id, H5D_COMPACT) >= 0; });
  return creation;
}

/// The dataspace of one value, for attributes.
inline hid_t scalar_space() {
  static const hid_t space = checked_id(H5Screate(H5S_SCALAR), "scalar_space");
  return space;
}

/// A dataset of `type` over `space` under the checksum policy: compact up to
/// kCompactDatasetBytes, else chunked (chunks of at most kChecksummedChunkBytes,
/// split along the first dimension) with the Fletcher32 filter.
inline H5::DataSet create_checksummed_dataset(H5::Group& group, const std::string& name,
                                              const H5::DataType& type,
                                              const H5::DataSpace& space) {
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) space.getSimpleExtentDims(dims.data());
  const auto points = static_cast<std::size_t>(space.getSimpleExtentNpoints());
  if (points * type.getSize() <= kCompactDatasetBytes || rank == 0) {
    const hid_t id = H5Dcreate2(group.getId(), name.c_str(), type.getId(), space.getId(),
                                H5P_DEFAULT, compact_dataset_creation(), H5P_DEFAULT);
    if (id < 0) throw H5::GroupIException("create_checksummed_dataset", "H5Dcreate2 failed");
    H5::DataSet dataset(id);
    H5Idec_ref(id);  // the wrapper took its own reference
    return dataset;
  }
  const std::size_t row_bytes = points / std::max<hsize_t>(dims[0], 1) * type.getSize();
  std::vector<hsize_t> chunk = dims;
  chunk[0] = std::clamp<hsize_t>(kChecksummedChunkBytes / std::max<std::size_t>(row_bytes, 1), 1,
                                 std::max<hsize_t>(dims[0], 1));
  H5::DSetCreatPropList creation;
  creation.setChunk(rank, chunk.data());
  creation.setFletcher32();
  return group.createDataSet(name, type, space, creation);
}

// ---------------------------------------------------------------------------
// Strings and attributes

/// UTF-8 strings: variable length (read by h5py as str) unless `length` is given.
inline H5::StrType utf8_string_type(std::size_t length = H5T_VARIABLE) {
  auto type = copy_of<H5::StrType>(H5T_C_S1);
  type.setSize(length);
  type.setCset(H5T_CSET_UTF8);
  if (length != H5T_VARIABLE) type.setStrpad(H5T_STR_NULLPAD);  // numpy's 'S<n>'
  return type;
}

/// A scalar attribute of HDF5's predefined `file_type` from `value`, of `memory_type`.
/// Through the C API, with HDF5's own type ids: the wrappers' objects cost
/// more than the attribute (a scalar attribute took ~27 K instructions).
inline void write_scalar_attribute(hid_t object, const char* name, hid_t file_type,
                                   hid_t memory_type, const void* value) {
  const hid_t attribute =
      H5Acreate2(object, name, file_type, scalar_space(), H5P_DEFAULT, H5P_DEFAULT);
  if (attribute < 0) throw H5::AttributeIException("write_attribute", "H5Acreate2 failed");
  const herr_t written = H5Awrite(attribute, memory_type, value);
  H5Aclose(attribute);
  if (written < 0) throw H5::AttributeIException("write_attribute", "H5Awrite failed");
}

template <class Number>
void write_attribute(H5::H5Object& object, const char* name, hid_t file_type, hid_t memory_type,
                     Number value) {
  write_scalar_attribute(object.getId(), name, file_type, memory_type, &value);
}

/// The companion attribute that holds the Fletcher32 checksum of a long text.
inline std::string checksum_attribute_name(std::string_view name) {
  return std::string(name) + "_fletcher32";
}

inline std::uint32_t text_checksum(std::string_view text) {
  return fletcher32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

/// A fixed-length UTF-8 string exactly as long as `value` (NUL-padded to one
/// byte when empty), and for a text beyond kMaxHeaderText its checksum.
inline void write_attribute(H5::H5Object& object, const char* name, std::string_view value) {
  std::string stored(value);
  stored.resize(std::max<std::size_t>(stored.size(), 1), '\0');
  const H5::StrType type = utf8_string_type(stored.size());
  write_scalar_attribute(object.getId(), name, type.getId(), type.getId(), stored.data());
  if (value.size() > kMaxHeaderText) {
    write_attribute(object, checksum_attribute_name(name).c_str(), H5T_STD_U32LE,
                    H5T_NATIVE_UINT32, text_checksum(value));
  }
}

/// A string attribute, fixed-length (this writer) or variable-length (results
/// written before the checksum policy); checked against its companion checksum if it has one.
inline std::string read_string_attribute(const H5::H5Object& object, const char* name) {
  const H5::Attribute attribute = object.openAttribute(name);
  const H5::StrType type = attribute.getStrType();
  std::string value;
  if (type.isVariableStr()) {
    attribute.read(type, value);
  } else {
    value.assign(type.getSize(), '\0');
    attribute.read(type, value.data());
    value.erase(value.find_last_not_of('\0') + 1);  // H5T_STR_NULLPAD
  }
  const std::string checksum_name = checksum_attribute_name(name);
  if (object.attrExists(checksum_name)) {
    std::uint32_t stored = 0;
    object.openAttribute(checksum_name).read(H5::PredType::NATIVE_UINT32, &stored);
    if (stored != text_checksum(value)) {
      throw CorruptData(fmt::format("attribute '{}' does not match its checksum", name));
    }
  }
  return value;
}

template <class Number>
Number read_number_attribute(const H5::H5Object& object, const char* name,
                             const H5::PredType& memory_type) {
  Number value{};
  object.openAttribute(name).read(memory_type, &value);
  return value;
}

inline void require_attribute(const H5::H5Object& object, const char* name, const fs::path& path) {
  if (!object.attrExists(name)) {
    throw ResultFileError(fmt::format("{} is corrupt: no '{}' attribute", quoted(path), name));
  }
}

}  // namespace quadsim::io::detail
