#pragma once
// A zlib stream (RFC 1950, deflate of RFC 1951) of a shuffled HDF5 chunk, fast
// enough to keep up with the simulation on the second core. After HDF5's shuffle
// filter a chunk of doubles is eight byte planes: the sign/exponent and top
// mantissa planes are few-valued or run-heavy, the low mantissa planes noise.
// Each plane becomes one deflate block, whichever is smaller of
//   - a dynamic Huffman block of literals and distance-1 runs, or
//   - stored bytes.
// General LZ77 matching finds little in either kind of plane and costs most of
// zlib's time; this encoder does one counting pass and one coding pass per plane.
// Any inflate (zlib, HDF5's deflate filter, h5py, MATLAB) reads the result.

#include <cstddef>
#include <cstdint>
#include <span>

namespace quadsim::io {

/// Most bytes deflate_planes() writes for `size` input bytes in planes of
/// `plane_size` bytes (stored blocks at worst, plus headers and trailer).
std::size_t deflate_planes_bound(std::size_t size, std::size_t plane_size);

/// Writes the zlib stream of `data` into `out`, coding each consecutive
/// `plane_size` bytes (the last plane may be shorter) as its own block. `out`
/// must hold deflate_planes_bound() bytes. Returns the bytes written.
std::size_t deflate_planes(std::span<const std::uint8_t> data, std::size_t plane_size,
                           std::span<std::uint8_t> out);

/// The Adler-32 checksum of `data` (RFC 1950 §8.2) that ends a zlib stream,
/// equal to zlib's adler32_z(1, data, size).
std::uint32_t adler32(std::span<const std::uint8_t> data);

/// HDF5's shuffle filter over `count` doubles of `values` into `out`, as for a
/// chunk of `elements` doubles (count <= elements): byte j of element i goes to
/// out[j * elements + i], and the bytes of elements past `count` are zero.
void shuffle_doubles(const double* values, std::size_t count, std::size_t elements,
                     std::uint8_t* out);

}  // namespace quadsim::io
