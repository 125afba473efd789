// Deflate's codes (RFC 1951 §3.2.2, §3.2.7) for the trajectory chunk encoder
// (plane_deflate.cpp): the alphabets, sets of their symbols, length-limited
// Huffman code lengths, canonical codes, and the run-length coding of the code
// lengths. Internal to quadsim_results.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace quadsim::io::detail {

// RFC 1951 §3.2.5–3.2.7.
inline constexpr unsigned kMaxCodeBits = 15;
inline constexpr unsigned kMaxCodeLengthCodeBits = 7;
// 0..255 bytes, 256 the end of block, 257..285 lengths.
inline constexpr std::size_t kLiteralLengthSymbols = 286;
inline constexpr std::size_t kEndOfBlock = 256;
inline constexpr std::size_t kCodeLengthSymbols = 19;

inline constexpr std::array<std::uint8_t, kCodeLengthSymbols> kCodeLengthOrder = {
    16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

inline constexpr std::array<std::uint8_t, kCodeLengthSymbols> kCodeLengthExtraBits = {
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 3, 7};

/// A set of literal/length symbols, as a bitmap. Short runs' planes hold a few
/// dozen bytes (11 rows x the width), so whatever walks the whole 286-symbol
/// alphabet costs more than the plane: the code is built over the symbols that
/// occur, which this visits in ascending order, as a walk over the alphabet would.
class SymbolSet {
 public:
  void add(std::size_t symbol) { words_[symbol / 64] |= std::uint64_t{1} << (symbol % 64); }

  std::size_t size() const {
    std::size_t count = 0;
    for (std::uint64_t word : words_) count += static_cast<std::size_t>(std::popcount(word));
    return count;
  }

  /// The bytes' part of size(): the symbols below 256.
  std::size_t byte_count() const {
    std::size_t count = 0;
    for (std::size_t w = 0; w < kByteWords; ++w) {
      count += static_cast<std::size_t>(std::popcount(words_[w]));
    }
    return count;
  }

  /// Calls visit(symbol) for each member, ascending.
  template <class Visit>
  void for_each(Visit&& visit) const {
    for_each_in_words(words_.size(), visit);
  }

  /// Calls visit(byte) for each member below 256, ascending.
  template <class Visit>
  void for_each_byte(Visit&& visit) const {
    for_each_in_words(kByteWords, visit);
  }

 private:
  static constexpr std::size_t kByteWords = 256 / 64;

  template <class Visit>
  void for_each_in_words(std::size_t words, Visit& visit) const {
    for (std::size_t w = 0; w < words; ++w) {
      for (std::uint64_t bits = words_[w]; bits != 0; bits &= bits - 1) {
        visit(64 * w + static_cast<std::size_t>(std::countr_zero(bits)));
      }
    }
  }

  std::array<std::uint64_t, (kLiteralLengthSymbols + 63) / 64> words_{};
};

/// A Huffman leaf's sort key: weight above, symbol below (ties by symbol, so
/// that the code is deterministic). Weights are 32-bit, symbols under 2^16.
constexpr std::uint64_t leaf_key(std::uint32_t weight, std::size_t symbol) {
  return (std::uint64_t{weight} << 16) | symbol;
}

/// Sorts the `n` leaf_key()s of `leaves`, given in ascending symbol order, as
/// std::sort would. A plane's few hundred leaves sorted by comparisons cost about
/// as much as the rest of its code planning (mispredicted branches): a stable
/// radix sort of the weights, a byte a pass, keeps equal weights in symbol
/// order, so it gives std::sort's order without comparing. A few leaves are
/// sorted by insertion, in fewer steps than the radix sort's 256 buckets.
inline void sort_leaves(std::uint64_t* leaves, std::size_t n) {
  constexpr std::size_t kInsertionLeaves = 32;
  if (n <= kInsertionLeaves) {
    for (std::size_t i = 1; i < n; ++i) {
      const std::uint64_t key = leaves[i];
      std::size_t j = i;
      for (; j > 0 && leaves[j - 1] > key; --j) leaves[j] = leaves[j - 1];
      leaves[j] = key;
    }
    return;
  }
  std::uint64_t weights = 0;
  for (std::size_t i = 0; i < n; ++i) weights |= leaves[i];
  std::array<std::uint64_t, kLiteralLengthSymbols> buffer;
  std::uint64_t* from = leaves;
  std::uint64_t* to = buffer.data();
  for (unsigned shift = 16; (weights >> shift) != 0; shift += 8) {
    std::array<std::uint32_t, 256> start{};
    for (std::size_t i = 0; i < n; ++i) ++start[(from[i] >> shift) & 0xFF];
    std::uint32_t position = 0;
    for (std::uint32_t& bucket : start) position += std::exchange(bucket, position);
    for (std::size_t i = 0; i < n; ++i) to[start[(from[i] >> shift) & 0xFF]++] = from[i];
    std::swap(from, to);
  }
  if (from != leaves) std::copy_n(from, n, leaves);
}

/// Code lengths limited to `limit` bits for the `n` >= 2 leaves of `leaves`
/// (leaf_key()s in ascending symbol order, at most kLiteralLengthSymbols),
/// written to lengths[symbol] of each leaf; other entries of `lengths` are left
/// as they are. Returns the bits the code takes for the weights (sum of weight
/// x length).
inline std::uint64_t huffman_lengths(std::uint64_t* leaves, std::size_t n, unsigned limit,
                                     std::uint8_t* lengths) {
  sort_leaves(leaves, n);

  // Moffat and Katajainen's in-place minimum-redundancy code ("In-place
  // calculation of minimum-redundancy codes", 1995): weights sorted ascending
  // in, code lengths out, longest first.
  std::array<std::uint64_t, kLiteralLengthSymbols> a;
  a[0] = (leaves[0] >> 16) + (leaves[1] >> 16);
  a[1] = leaves[1] >> 16;
  for (std::size_t i = 2; i < n; ++i) a[i] = leaves[i] >> 16;
  std::size_t root = 0;
  std::size_t leaf = 2;
  for (std::size_t next = 1; next + 1 < n; ++next) {
    if (leaf >= n || a[root] < a[leaf]) {
      a[next] = a[root];
      a[root++] = next;
    } else {
      a[next] = a[leaf++];
    }
    if (leaf >= n || (root < next && a[root] < a[leaf])) {
      a[next] += a[root];
      a[root++] = next;
    } else {
      a[next] += a[leaf++];
    }
  }
  a[n - 2] = 0;
  for (std::size_t next = n - 2; next-- > 0;) a[next] = a[a[next]] + 1;
  std::array<std::size_t, 64> count_of_length{};
  {
    std::size_t available = 1;
    std::size_t used = 0;
    std::size_t depth = 0;
    std::ptrdiff_t internal = static_cast<std::ptrdiff_t>(n) - 2;
    std::ptrdiff_t next = static_cast<std::ptrdiff_t>(n) - 1;
    while (available > 0) {
      while (internal >= 0 && a[static_cast<std::size_t>(internal)] == depth) {
        ++used;
        --internal;
      }
      while (available > used) {
        a[static_cast<std::size_t>(next--)] = depth;
        --available;
      }
      available = 2 * used;
      ++depth;
      used = 0;
    }
  }
  // Depths stay far below 64: depth d needs a total weight of Fibonacci(d + 2).
  for (std::size_t i = 0; i < n; ++i) ++count_of_length[a[i]];

  // Over-long codes: move them to `limit`, then make the code complete again by
  // trading a leaf at `limit` for a split one level higher (as miniz does).
  std::size_t total = 0;
  for (std::size_t length = limit + 1; length < count_of_length.size(); ++length) {
    count_of_length[limit] += count_of_length[length];
    count_of_length[length] = 0;
  }
  for (std::size_t length = 1; length <= limit; ++length) {
    total += count_of_length[length] << (limit - length);
  }
  while (total != (std::size_t{1} << limit)) {
    --count_of_length[limit];
    for (std::size_t length = limit - 1; length > 0; --length) {
      if (count_of_length[length] > 0) {
        --count_of_length[length];
        count_of_length[length + 1] += 2;
        break;
      }
    }
    --total;
  }

  // The rarest symbols get the longest codes.
  std::uint64_t coded_bits = 0;
  std::size_t i = 0;
  for (std::size_t length = limit; length > 0; --length) {
    for (std::size_t k = 0; k < count_of_length[length]; ++k, ++i) {
      lengths[leaves[i] & 0xFFFF] = static_cast<std::uint8_t>(length);
      coded_bits += (leaves[i] >> 16) * length;
    }
  }
  return coded_bits;
}

/// The low `length` bits of `value` in reverse order.
constexpr unsigned reversed_bits(unsigned value, unsigned length) {
  value = ((value & 0x5555u) << 1) | ((value >> 1) & 0x5555u);
  value = ((value & 0x3333u) << 2) | ((value >> 2) & 0x3333u);
  value = ((value & 0x0F0Fu) << 4) | ((value >> 4) & 0x0F0Fu);
  value = ((value & 0x00FFu) << 8) | ((value >> 8) & 0x00FFu);
  return value >> (16 - length);
}

/// Canonical codes (RFC 1951 §3.2.2), bit-reversed for LSB-first output, of
/// the symbols for_each_symbol(visit) visits in ascending order: all with a
/// length, and any without. Only their entries of `codes` are written.
template <class ForEachSymbol>
void canonical_codes(const std::uint8_t* lengths, ForEachSymbol&& for_each_symbol,
                     std::uint16_t* codes) {
  std::array<std::uint16_t, kMaxCodeBits + 2> count{}, next{};
  for_each_symbol([&](std::size_t s) { ++count[lengths[s]]; });
  count[0] = 0;
  std::uint16_t code = 0;
  for (std::size_t bits = 1; bits <= kMaxCodeBits; ++bits) {
    code = static_cast<std::uint16_t>((code + count[bits - 1]) << 1);
    next[bits] = code;
  }
  for_each_symbol([&](std::size_t s) {
    const unsigned length = lengths[s];
    if (length > 0) codes[s] = static_cast<std::uint16_t>(reversed_bits(next[length]++, length));
  });
}

/// Calls emit(symbol, extra) for the tokens of a maximal run of `run` >= 1
/// equal code lengths `length`, run-length coded with symbols 16–18 (RFC 1951
/// §3.2.7): repeats of a length, or of zero, as few tokens as possible.
/// Always inlined: as a call per run it costs a small plane's planning 8 %.
template <class Emit>
[[gnu::always_inline]] inline void for_each_length_token(std::uint8_t length, std::size_t run, Emit&& emit) {
  if (length == 0) {
    for (; run >= 11; run -= std::min<std::size_t>(run, 138)) {
      emit(18, static_cast<std::uint8_t>(std::min<std::size_t>(run, 138) - 11));
    }
    if (run >= 3) {
      emit(17, static_cast<std::uint8_t>(run - 3));
      run = 0;
    }
  } else {
    emit(length, 0);
    --run;
    for (; run >= 3; run -= std::min<std::size_t>(run, 6)) {
      emit(16, static_cast<std::uint8_t>(std::min<std::size_t>(run, 6) - 3));
    }
  }
  for (; run > 0; --run) emit(length, 0);
}

}  // namespace quadsim::io::detail
