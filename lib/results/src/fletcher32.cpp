#include "quadsim/io/fletcher32.hpp"

#include "lane_sum.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace quadsim::io {
namespace {

/// sum(w_i) and sum((n - i) w_i) of the n 16-bit big-endian words at `byte`.
struct BlockSums {
  std::uint32_t plain = 0;
  std::uint32_t weighted = 0;
};
BlockSums block_sums(const std::uint8_t* byte, std::uint32_t n) {
  BlockSums sums;
  std::uint32_t i = 0;
#if defined(__SSE2__)
  // Eight words a step (SSE2 is part of x86-64). pmaddwd multiplies signed
  // words, so each word's high and low bytes are weighted apart: w = 256 h + l.
  // Over the m steps, (8m - i) = 8 (m - 1 - p) + (8 - j) for word j of step p:
  // 8 times the sum over the steps of the plain sums before each, plus the
  // weights 8..1 within a step.
  const std::uint32_t steps = n / 8;
  const __m128i zero = _mm_setzero_si128();
  const __m128i low_bytes = _mm_set1_epi16(0x00FF);
  const __m128i weights = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
  __m128i high_sums = zero, all_sums = zero, sums_before = zero;
  __m128i high_weighted = zero, low_weighted = zero;
  for (std::uint32_t step = 0; step < steps; ++step, byte += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(byte));
    // Little-endian lanes: a word's first (high) byte is the lane's low byte.
    const __m128i high = _mm_and_si128(v, low_bytes);
    const __m128i low = _mm_srli_epi16(v, 8);
    sums_before = _mm_add_epi32(sums_before, _mm_add_epi32(_mm_slli_epi32(high_sums, 8),
                                                           _mm_sub_epi32(all_sums, high_sums)));
    high_sums = _mm_add_epi32(high_sums, _mm_sad_epu8(high, zero));
    all_sums = _mm_add_epi32(all_sums, _mm_sad_epu8(v, zero));
    high_weighted = _mm_add_epi32(high_weighted, _mm_madd_epi16(high, weights));
    low_weighted = _mm_add_epi32(low_weighted, _mm_madd_epi16(low, weights));
  }
  using detail::lane_sum;
  const std::uint32_t high_sum = lane_sum(high_sums);
  sums.plain = 256 * high_sum + (lane_sum(all_sums) - high_sum);
  // Relative to the steps' end 8m; the words after it add n - 8m per word.
  sums.weighted = 8 * lane_sum(sums_before) + 256 * lane_sum(high_weighted) +
                  lane_sum(low_weighted) + (n - 8 * steps) * sums.plain;
  i = 8 * steps;
#endif
  for (; i < n; ++i, byte += 2) {
    const std::uint32_t word = static_cast<std::uint32_t>(byte[0]) << 8 | byte[1];
    sums.plain += word;
    sums.weighted += (n - i) * word;
  }
  return sums;
}

}  // namespace

std::uint32_t fletcher32(std::span<const std::uint8_t> data) {
  // 360 words is the most whose sums cannot overflow 32 bits between folds.
  constexpr std::size_t kWordsBetweenFolds = 360;
  const auto fold = [](std::uint32_t sum) { return (sum & 0xffffU) + (sum >> 16); };
  const std::uint8_t* byte = data.data();
  std::size_t words = data.size() / 2;
  std::uint32_t sum1 = 0;
  std::uint32_t sum2 = 0;
  while (words > 0) {
    const std::size_t block = words < kWordsBetweenFolds ? words : kWordsBetweenFolds;
    words -= block;
    // HDF5 adds word i to sum1 and then sum1 to sum2, word by word; over a block
    // of n words that is sum1 + sum(w_i) and sum2 + n sum1 + sum((n - i) w_i),
    // the same numbers (all mod 2^32), in a loop the compiler vectorizes.
    const auto n = static_cast<std::uint32_t>(block);
    const BlockSums sums = block_sums(byte, n);
    byte += 2 * block;
    sum2 += n * sum1 + sums.weighted;
    sum1 += sums.plain;
    sum1 = fold(sum1);
    sum2 = fold(sum2);
  }
  if (data.size() % 2 != 0) {
    sum1 += static_cast<std::uint32_t>(*byte) << 8;
    sum2 += sum1;
    sum1 = fold(sum1);
    sum2 = fold(sum2);
  }
  sum1 = fold(sum1);
  sum2 = fold(sum2);
  return sum2 << 16 | sum1;
}

std::size_t append_fletcher32(std::uint8_t* data, std::size_t size) {
  const std::uint32_t checksum = fletcher32(std::span<const std::uint8_t>(data, size));
  for (std::size_t i = 0; i < kFletcher32Bytes; ++i) {
    data[size + i] = static_cast<std::uint8_t>(checksum >> (8 * i));
  }
  return size + kFletcher32Bytes;
}

}  // namespace quadsim::io
