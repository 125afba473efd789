#pragma once
// HDF5's Fletcher32 checksum (H5_checksum_fletcher32 in H5checksum.c), which its
// Fletcher32 filter (H5Zfletcher32.c) appends to each chunk, after the filters
// before it in the pipeline: over the shuffled and deflated bytes of a
// /trajectory chunk. The writer filters chunks itself (H5Dwrite_chunk), so it
// appends the checksum itself; HDF5, h5py and any reader with the filter verify
// it when they read the chunk back.

#include <cstddef>
#include <cstdint>
#include <span>

namespace quadsim::io {

/// Bytes the Fletcher32 filter appends to a chunk.
inline constexpr std::size_t kFletcher32Bytes = 4;

/// The checksum of `data` exactly as HDF5 computes it: 16-bit words read big-end
/// first (an odd last byte is the high half of a word), two running sums
/// folded to 16 bits (end-around carry) every 360 words and at the end; the
/// second sum is the high half of the result.
std::uint32_t fletcher32(std::span<const std::uint8_t> data);

/// Writes fletcher32(data) little-endian into the kFletcher32Bytes after it, as
/// the filter stores it (UINT32ENCODE), and returns the new size. `data` must be
/// followed by that much room.
std::size_t append_fletcher32(std::uint8_t* data, std::size_t size);

}  // namespace quadsim::io
