#include "quadsim/io/fletcher32.hpp"

namespace quadsim::io {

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
    std::uint32_t plain = 0;
    std::uint32_t weighted = 0;
    const auto n = static_cast<std::uint32_t>(block);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t word = static_cast<std::uint32_t>(byte[2 * i]) << 8 | byte[2 * i + 1];
      plain += word;
      weighted += (n - i) * word;
    }
    byte += 2 * block;
    sum2 += n * sum1 + weighted;
    sum1 += plain;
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
