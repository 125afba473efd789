// The horizontal sum the SSE2 checksums (Adler-32 in plane_deflate.cpp,
// Fletcher32 in fletcher32.cpp) end each block with.
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>

#include <cstdint>

namespace quadsim::io::detail {

/// Sum of the four 32-bit lanes of `v`, mod 2^32.
inline std::uint32_t lane_sum(__m128i v) {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(v));
}

}  // namespace quadsim::io::detail
#endif
