#include "quadsim/io/plane_deflate.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "deflate_codes.hpp"
#include "lane_sum.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace quadsim::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the shuffle reads doubles as their IEEE_F64LE file bytes");

using namespace detail;

// RFC 1951 §3.2.5–3.2.7.
constexpr std::size_t kDistanceCodes = 2;  // code 0 (distance 1) is the only one used
constexpr std::size_t kMinRun = 3;
constexpr std::size_t kMaxRun = 258;
constexpr std::size_t kMaxStoredBlock = 65535;
// Per stored block: up to 2 bytes for its 3 header bits and the byte alignment,
// then LEN and NLEN.
constexpr std::size_t kStoredBlockOverhead = 2 + 4;

struct LengthCode {
  std::uint16_t symbol = 0;
  std::uint8_t extra_bits = 0;
  std::uint16_t extra_value = 0;
};

/// The length symbol, extra bits and their value of every match length 3..258
/// (RFC 1951 §3.2.5; 258 has a symbol of its own, 285, with no extra bits).
constexpr std::array<LengthCode, kMaxRun + 1> make_length_codes() {
  constexpr std::array<std::uint16_t, 29> base = {3,  4,  5,  6,  7,  8,  9,  10,  11,  13,
                                                  15, 17, 19, 23, 27, 31, 35, 43,  51,  59,
                                                  67, 83, 99, 115, 131, 163, 195, 227, 258};
  constexpr std::array<std::uint8_t, 29> extra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  std::array<LengthCode, kMaxRun + 1> codes{};
  for (std::size_t code = 0; code < base.size(); ++code) {
    const std::size_t last = code + 1 < base.size() ? base[code + 1] - 1u : kMaxRun;
    for (std::size_t length = base[code]; length <= last; ++length) {
      codes[length] = {static_cast<std::uint16_t>(257 + code), extra[code],
                       static_cast<std::uint16_t>(length - base[code])};
    }
  }
  return codes;
}
constexpr std::array<LengthCode, kMaxRun + 1> kLengthCodes = make_length_codes();

/// Calls literal(byte) and run(length) for the tokens of `bytes`: each byte as a
/// literal, then any repeats of it as distance-1 matches of 3..258 bytes.
template <class Literal, class Run>
inline void for_each_token(const std::uint8_t* bytes, std::size_t size, Literal&& literal,
                           Run&& run) {
  std::size_t i = 0;
  while (i < size) {
    const std::uint8_t byte = bytes[i];
    literal(byte);
    std::size_t next = i + 1;
    while (next < size && bytes[next] == byte) ++next;
    std::size_t repeats = next - i - 1;
    i = next;
    while (repeats >= kMinRun) {
      std::size_t length = std::min(repeats, kMaxRun);
      // Never leave a remainder too short for a match of its own.
      if (repeats > kMaxRun && repeats - kMaxRun < kMinRun) length = repeats - kMinRun;
      run(length);
      repeats -= length;
    }
    for (; repeats > 0; --repeats) literal(byte);
  }
}

/// LSB-first bit output (RFC 1951 §3.1.1) into a buffer known to be big enough,
/// with 8 bytes to spare past the end: whole words are stored and the position
/// moves on by the bytes completed. Hot loops work on a local copy, which the
/// compiler keeps in registers.
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* out) : out_(out) {}

  /// Appends the low `count` (<= 32) bits of `value`; higher bits must be zero.
  void put(std::uint64_t value, unsigned count) {
    bits_ |= value << pending_;
    pending_ += count;
    if (pending_ >= 32) flush_word();
  }

  /// Appends two codes of at most 15 bits each (one overflow check for both).
  void put_two(std::uint64_t first, unsigned first_count, std::uint64_t second,
               unsigned second_count) {
    bits_ |= first << pending_;
    pending_ += first_count;
    bits_ |= second << pending_;
    pending_ += second_count;
    if (pending_ >= 32) flush_word();
  }

  /// Pads with zero bits to a byte boundary and writes out every pending byte.
  void align() {
    while (pending_ > 0) {
      *out_++ = static_cast<std::uint8_t>(bits_);
      bits_ >>= 8;
      pending_ = pending_ > 8 ? pending_ - 8 : 0;
    }
    bits_ = 0;
  }

  /// Byte output; only after align().
  void bytes(const std::uint8_t* data, std::size_t size) {
    std::memcpy(out_, data, size);
    out_ += size;
  }

  std::uint8_t* position() const { return out_; }

 private:
  void flush_word() {
    std::memcpy(out_, &bits_, sizeof(bits_));
    out_ += 4;
    bits_ >>= 32;
    pending_ -= 32;
  }

  std::uint8_t* out_;
  std::uint64_t bits_ = 0;
  unsigned pending_ = 0;
};

/// The code lengths of both alphabets as tokens.
struct CodeLengthTokens {
  struct Token {
    std::uint8_t symbol;
    std::uint8_t extra;
  };
  std::array<Token, kLiteralLengthSymbols + kDistanceCodes> tokens;
  std::size_t size = 0;

  void add_run(std::uint8_t length, std::size_t run) {
    for_each_length_token(length, run, [&](std::uint8_t symbol, std::uint8_t extra) {
      tokens[size++] = {symbol, extra};
    });
  }
};

std::size_t stored_blocks(std::size_t size) {
  return std::max<std::size_t>(1, (size + kMaxStoredBlock - 1) / kMaxStoredBlock);
}

void write_stored(BitWriter& out, const std::uint8_t* bytes, std::size_t size) {
  std::size_t done = 0;
  do {
    const std::size_t piece = std::min(size - done, kMaxStoredBlock);
    out.put(0, 3);  // BFINAL 0, BTYPE 00
    out.align();
    const std::array<std::uint8_t, 4> header = {
        static_cast<std::uint8_t>(piece), static_cast<std::uint8_t>(piece >> 8),
        static_cast<std::uint8_t>(~piece), static_cast<std::uint8_t>(~piece >> 8)};
    out.bytes(header.data(), header.size());
    out.bytes(bytes + done, piece);
    done += piece;
  } while (done < size);
}

/// Symbol counts of one plane's tokens, the end of block's one included.
struct PlaneStatistics {
  std::array<std::uint32_t, kLiteralLengthSymbols> frequencies{};
  SymbolSet present;  // the symbols counted
  std::uint64_t extra_bits = 0;  // of the run lengths
  std::uint64_t runs = 0;

  /// Adds the symbols from `first` to before `end` that were counted to `present`.
  void mark_counted(std::size_t first, std::size_t end) {
    for (std::size_t s = first; s < end; ++s) {
      if (frequencies[s] > 0) present.add(s);
    }
  }
};

/// Planes below 1 KiB (a short run's: 11 rows x the width) are counted and
/// planned differently: fixed per-plane costs are most of their cost.
constexpr std::size_t kSmallPlane = 1024;

/// Literals only: a plain byte histogram. Four interleaved for all but small
/// planes, so that repeated bytes do not wait on each other's increments; for
/// small ones zeroing and summing four histograms costs more than the bytes.
PlaneStatistics count_literals(const std::uint8_t* bytes, std::size_t size) {
  PlaneStatistics statistics;
  if (size < kSmallPlane) {
    for (std::size_t i = 0; i < size; ++i) {
      ++statistics.frequencies[bytes[i]];
      statistics.present.add(bytes[i]);
    }
  } else {
    std::array<std::array<std::uint32_t, 256>, 4> partial{};
    std::size_t i = 0;
    for (; i + 4 <= size; i += 4) {
      ++partial[0][bytes[i]];
      ++partial[1][bytes[i + 1]];
      ++partial[2][bytes[i + 2]];
      ++partial[3][bytes[i + 3]];
    }
    for (; i < size; ++i) ++partial[0][bytes[i]];
    for (std::size_t b = 0; b < 256; ++b) {
      statistics.frequencies[b] = partial[0][b] + partial[1][b] + partial[2][b] + partial[3][b];
    }
    statistics.mark_counted(0, 256);
  }
  statistics.frequencies[kEndOfBlock] = 1;
  statistics.present.add(kEndOfBlock);
  return statistics;
}

/// f log2 f of the counts below 64, which most symbols of small planes have.
const std::array<double, 64>& small_count_log_counts() {
  static const std::array<double, 64> terms = [] {
    std::array<double, 64> table{};
    for (std::size_t count = 2; count < table.size(); ++count) {
      const auto f = static_cast<double>(count);
      table[count] = f * std::log2(f);
    }
    return table;
  }();
  return terms;
}

/// n log2 n - sum of f log2 f over the counts f of the symbols for_each_symbol
/// visits, n their total: n H, the fewest bits any code of those symbols needs
/// for these counts (Shannon).
template <class ForEachSymbol>
double entropy_bits(const PlaneStatistics& statistics, double n, ForEachSymbol&& for_each_symbol) {
  const auto& small_terms = small_count_log_counts();
  double sum = 0.0;
  for_each_symbol([&](std::size_t s) {
    const std::uint32_t count = statistics.frequencies[s];
    if (count < small_terms.size()) {
      sum += small_terms[count];
    } else {
      const auto f = static_cast<double>(count);
      sum += f * std::log2(f);
    }
  });
  return n * std::log2(n) - sum;
}

/// Whether a literal code is worth building for a plane of these counts. No
/// literal code beats Shannon's bound, so a plane within 2 % of 8 bits a byte
/// (the low mantissa bytes) is stored without building one: its code table
/// would cost about what it saves. A plane of at most 128 distinct bytes has
/// at most 7 bits a byte of entropy, far inside the cut, so its logarithms
/// need not be taken.
bool worth_coding(const PlaneStatistics& literal_counts, std::size_t size,
                  std::uint64_t stored_bits) {
  constexpr double kWorthCoding = 0.98;
  constexpr std::size_t kBytesBelowTheCut = 128;
  return literal_counts.present.byte_count() <= kBytesBelowTheCut ||
         entropy_bits(literal_counts, static_cast<double>(size),
                      [&](auto visit) { literal_counts.present.for_each_byte(visit); }) <
             kWorthCoding * static_cast<double>(stored_bits);
}

/// `literal_bytes`: the bytes of `bytes` (count_literals' present set), which
/// all start a token as a literal.
PlaneStatistics count_tokens(const std::uint8_t* bytes, std::size_t size,
                             const SymbolSet& literal_bytes) {
  PlaneStatistics statistics;
  statistics.present = literal_bytes;
  for_each_token(
      bytes, size, [&](std::uint8_t byte) { ++statistics.frequencies[byte]; },
      [&](std::size_t length) {
        const LengthCode& code = kLengthCodes[length];
        ++statistics.frequencies[code.symbol];
        statistics.extra_bits += code.extra_bits;
        ++statistics.runs;
      });
  statistics.frequencies[kEndOfBlock] = 1;
  statistics.present.add(kEndOfBlock);
  statistics.mark_counted(kEndOfBlock + 1, kLiteralLengthSymbols);
  return statistics;
}

/// The bits of an optimal prefix code for the `count` <= 4 weights of
/// `weights` (Huffman's: the sum of the merged weights).
std::uint64_t optimal_code_bits(std::array<std::uint64_t, 4> weights, std::size_t count) {
  for (std::size_t i = 1; i < count; ++i) {
    for (std::size_t j = i; j > 0 && weights[j] < weights[j - 1]; --j) {
      std::swap(weights[j], weights[j - 1]);
    }
  }
  std::uint64_t bits = 0;
  for (std::size_t first = 0; first + 1 < count; ++first) {
    weights[first + 1] += weights[first];
    bits += weights[first + 1];
    for (std::size_t j = first + 1; j + 1 < count && weights[j] > weights[j + 1]; ++j) {
      std::swap(weights[j], weights[j + 1]);
    }
  }
  return bits;
}

/// Whether plan_block(statistics).bits may be below `stored_bits`: false when
/// a lower bound from the symbols counted shows that it is not. In a short
/// run's planes of a few dozen noisy bytes the code table costs more than the
/// code saves; this shows it for most of them without building the codes.
/// The parts of the block:
///   - the header: 17 bits, and 18 code length code lengths (3 bits each):
///     the distance codes' lengths of 1 are sent as token 1 (a run of equal
///     lengths starts with the length itself), last but one in the order;
///   - the code-length tokens: the zero lengths between the coded symbols are
///     known, so are their tokens 0, 17 and 18 with their extra bits. A group
///     of r adjacent nonzero lengths (the last one's includes the two distance
///     codes) takes r tokens if r <= 3 (a 16 repeats three to six times),
///     else at least 1 + ceil((r - 1) / 6). Their code costs at least an
///     optimal code of the four kinds 0, 17, 18 and nonzero (giving a kind the
///     shortest code of its symbols makes a prefix code of the kinds), and a
///     bit a token;
///   - the run lengths' extra bits and distance codes: exact;
///   - the codes of the m symbols: at least m floor(log2 m) + 2 (m -
///     2^floor(log2 m)) bits for one of each (a complete tree as shallow as it
///     goes) and a bit for every repeat; where that leaves the block a chance,
///     their entropy (Shannon: code lengths meet Kraft's inequality), less a
///     bit for rounding.
/// The plane must not be empty: then plan_block() codes one symbol more.
bool may_beat(const PlaneStatistics& statistics, std::uint64_t stored_bits) {
  std::uint64_t symbols = 0;
  std::uint64_t repeats = 0;  // occurrences past each symbol's first
  std::array<std::uint64_t, kCodeLengthSymbols> zero_tokens{};  // at 0, 17 and 18
  std::uint64_t zero_extra_bits = 0;
  std::uint64_t nonzero_tokens = 0;
  std::size_t group = 0;
  const auto close_group = [&] {
    nonzero_tokens += group <= 3 ? group : 1 + (group - 1 + 5) / 6;
    group = 0;
  };
  std::size_t next_symbol = 0;
  statistics.present.for_each([&](std::size_t s) {
    ++symbols;
    repeats += statistics.frequencies[s] - 1;
    if (s > next_symbol) {
      close_group();
      for_each_length_token(0, s - next_symbol, [&](std::uint8_t symbol, std::uint8_t) {
        ++zero_tokens[symbol];
        zero_extra_bits += kCodeLengthExtraBits[symbol];
      });
    }
    ++group;
    next_symbol = s + 1;
  });
  group += kDistanceCodes;
  close_group();

  std::array<std::uint64_t, 4> token_kinds{};
  std::size_t kinds = 0;
  std::uint64_t tokens = 0;
  for (const std::uint64_t count :
       {zero_tokens[0], zero_tokens[17], zero_tokens[18], nonzero_tokens}) {
    if (count > 0) token_kinds[kinds++] = count;
    tokens += count;
  }
  constexpr std::size_t kCodeLengthCodesWithOne = 18;  // kCodeLengthOrder[17] == 1
  const std::uint64_t other_bits = 3 + 5 + 5 + 4 + 3 * kCodeLengthCodesWithOne +
                                   std::max(tokens, optimal_code_bits(token_kinds, kinds)) +
                                   zero_extra_bits + statistics.extra_bits + statistics.runs;

  const auto depth = static_cast<std::uint64_t>(std::bit_width(symbols) - 1);
  const std::uint64_t tree_bits = symbols * depth + 2 * (symbols - (std::uint64_t{1} << depth));
  if (other_bits + tree_bits + repeats >= stored_bits) return false;
  const double entropy =
      entropy_bits(statistics, static_cast<double>(symbols + repeats),
                   [&](auto visit) { statistics.present.for_each(visit); });
  return static_cast<double>(other_bits) + entropy - 1.0 < static_cast<double>(stored_bits);
}

/// Bytes equal to the one before: the noise planes have about one in 256, the
/// sign and exponent planes of slowly varying columns most of them. Eight at a
/// time: a byte of a ^ b is zero exactly when the high bit of
/// ~(((x & 0x7f..) + 0x7f..) | x | 0x7f..) is set, with no carries between bytes.
std::size_t count_repeats(const std::uint8_t* bytes, std::size_t size) {
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
  constexpr std::uint64_t kOnes = 0x0101010101010101ull;
  std::size_t repeats = 0;
  std::size_t i = 1;
#if defined(__SSE2__)
  // Sixteen at a time: pcmpeqb gives -1 a repeat, summed by byte lanes for
  // up to 255 steps, then by psadbw.
  constexpr std::size_t kStepsPerSum = 255;
  const __m128i zero = _mm_setzero_si128();
  while (i + 16 <= size) {
    __m128i counts = zero;
    for (std::size_t step = 0; step < kStepsPerSum && i + 16 <= size; ++step, i += 16) {
      const __m128i current = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes + i));
      const __m128i previous = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes + i - 1));
      counts = _mm_sub_epi8(counts, _mm_cmpeq_epi8(current, previous));
    }
    const __m128i sums = _mm_sad_epu8(counts, zero);
    repeats += static_cast<std::size_t>(_mm_cvtsi128_si32(sums)) +
               static_cast<std::size_t>(_mm_cvtsi128_si32(_mm_unpackhi_epi64(sums, sums)));
  }
#endif
  for (; i + 8 <= size; i += 8) {
    std::uint64_t current = 0;
    std::uint64_t previous = 0;
    std::memcpy(&current, bytes + i, sizeof(current));
    std::memcpy(&previous, bytes + i - 1, sizeof(previous));
    const std::uint64_t diff = current ^ previous;
    const std::uint64_t equal = ~(((diff & kLow7) + kLow7) | diff | kLow7) >> 7;  // 0/1 a byte
    repeats += static_cast<std::size_t>((equal * kOnes) >> 56);
  }
  for (; i < size; ++i) repeats += bytes[i] == bytes[i - 1] ? 1 : 0;
  return repeats;
}

/// A dynamic Huffman block's codes for one plane's statistics, and its size.
/// Filled by plan_block(); `lengths` holds only the `coded` symbols' entries.
struct DynamicBlock {
  SymbolSet coded;  // the literal/length symbols with a code
  std::array<std::uint8_t, kLiteralLengthSymbols> lengths;
  std::size_t literal_codes;  // HLIT + 257
  CodeLengthTokens tokens;
  std::array<std::uint8_t, kCodeLengthSymbols> token_lengths;
  std::size_t code_length_codes;  // HCLEN + 4
  std::uint64_t bits;             // the whole block, header included
};

void plan_block(const PlaneStatistics& statistics, DynamicBlock& block) {
  // Every symbol counted gets a code, and at least two do, so that the code is
  // complete (inflate refuses incomplete codes): with the end of block, a plane's
  // first byte makes two, but an empty one codes symbol 0 as well.
  block.coded = statistics.present;
  for (std::size_t s = 0; block.coded.size() < 2; ++s) block.coded.add(s);
  std::array<std::uint64_t, kLiteralLengthSymbols> leaves;
  std::size_t leaf_count = 0;
  block.coded.for_each([&](std::size_t s) {
    leaves[leaf_count++] = leaf_key(statistics.frequencies[s], s);
  });
  const std::uint64_t coded_bits =
      huffman_lengths(leaves.data(), leaf_count, kMaxCodeBits, block.lengths.data());

  // The lengths of both alphabets in symbol order: zero for the symbols without
  // a code, up to the last with one (HLIT, at least 257: the end of block has a
  // code), then the two distance codes' (one bit each). Their maximal runs of
  // equal lengths become the tokens.
  std::uint8_t run_length = 0;
  std::size_t run = 0;
  const auto extend_run = [&](std::uint8_t length, std::size_t count) {
    if (length != run_length) {
      if (run > 0) block.tokens.add_run(run_length, run);
      run_length = length;
      run = 0;
    }
    run += count;
  };
  block.tokens.size = 0;
  std::size_t next_symbol = 0;
  block.coded.for_each([&](std::size_t s) {
    if (s > next_symbol) extend_run(0, s - next_symbol);
    extend_run(block.lengths[s], 1);
    next_symbol = s + 1;
  });
  block.literal_codes = next_symbol;
  extend_run(1, kDistanceCodes);
  block.tokens.add_run(run_length, run);

  std::array<std::uint32_t, kCodeLengthSymbols> token_frequencies{};
  for (std::size_t t = 0; t < block.tokens.size; ++t) ++token_frequencies[block.tokens.tokens[t].symbol];
  std::array<std::uint64_t, kCodeLengthSymbols> token_leaves;
  std::size_t token_leaf_count = 0;
  for (std::size_t s = 0; s < kCodeLengthSymbols; ++s) {
    if (token_frequencies[s] > 0) {
      token_leaves[token_leaf_count++] = leaf_key(token_frequencies[s], s);
    }
  }
  for (std::size_t s = 0; token_leaf_count < 2; ++s) {
    if (token_frequencies[s] == 0) token_leaves[token_leaf_count++] = leaf_key(0, s);
  }
  block.token_lengths = {};
  const std::uint64_t token_coded_bits = huffman_lengths(
      token_leaves.data(), token_leaf_count, kMaxCodeLengthCodeBits, block.token_lengths.data());
  block.code_length_codes = kCodeLengthSymbols;
  while (block.code_length_codes > 4 &&
         block.token_lengths[kCodeLengthOrder[block.code_length_codes - 1]] == 0) {
    --block.code_length_codes;
  }

  block.bits = 3 + 5 + 5 + 4 + 3 * block.code_length_codes + token_coded_bits;
  for (std::size_t symbol = 16; symbol < kCodeLengthSymbols; ++symbol) {
    block.bits += std::uint64_t{token_frequencies[symbol]} * kCodeLengthExtraBits[symbol];
  }
  block.bits += coded_bits;
  block.bits += statistics.extra_bits + statistics.runs;  // a run's distance code is one bit
}

void write_dynamic(BitWriter& out, const DynamicBlock& block, const std::uint8_t* bytes,
                   std::size_t size, bool code_runs) {
  const auto& lengths = block.lengths;
  std::array<std::uint16_t, kLiteralLengthSymbols> codes;  // of the coded symbols
  canonical_codes(lengths.data(), [&](auto visit) { block.coded.for_each(visit); }, codes.data());
  std::array<std::uint16_t, kCodeLengthSymbols> token_codes;
  canonical_codes(
      block.token_lengths.data(),
      [](auto visit) {
        for (std::size_t s = 0; s < kCodeLengthSymbols; ++s) visit(s);
      },
      token_codes.data());
  out.put(2 << 1, 3);  // BFINAL 0, BTYPE 10
  out.put(block.literal_codes - 257, 5);
  out.put(kDistanceCodes - 1, 5);
  out.put(block.code_length_codes - 4, 4);
  for (std::size_t k = 0; k < block.code_length_codes; ++k) {
    out.put(block.token_lengths[kCodeLengthOrder[k]], 3);
  }
  for (std::size_t t = 0; t < block.tokens.size; ++t) {
    const auto [symbol, extra] = block.tokens.tokens[t];
    out.put(token_codes[symbol], block.token_lengths[symbol]);
    out.put(extra, kCodeLengthExtraBits[symbol]);
  }
  BitWriter bits = out;
  if (code_runs) {
    for_each_token(
        bytes, size, [&](std::uint8_t byte) { bits.put(codes[byte], lengths[byte]); },
        [&](std::size_t length) {
          const LengthCode& code = kLengthCodes[length];
          bits.put(codes[code.symbol], lengths[code.symbol]);
          // The extra bits, then distance code 0 (the one-bit code 0).
          bits.put(code.extra_value, code.extra_bits + 1u);
        });
  } else {
    std::size_t i = 0;
    for (; i + 2 <= size; i += 2) {
      bits.put_two(codes[bytes[i]], lengths[bytes[i]], codes[bytes[i + 1]], lengths[bytes[i + 1]]);
    }
    if (i < size) bits.put(codes[bytes[i]], lengths[bytes[i]]);
  }
  bits.put(codes[kEndOfBlock], lengths[kEndOfBlock]);
  out = bits;
}

/// One plane as the smallest of: stored, literals only, or literals and runs.
/// Runs are only tried where common enough to matter (one byte in 16 repeating
/// its predecessor): counting them costs about three times the histogram.
void write_plane(BitWriter& out, const std::uint8_t* bytes, std::size_t size) {
  constexpr std::size_t kRunsWorthTrying = 16;
  const std::uint64_t stored_bits = 8 * (size + 4 * stored_blocks(size));
  // A block that cannot be smaller than the stored one is never written, so
  // it need not be planned: small planes are bounded first.
  const bool small = size < kSmallPlane;
  const auto may_win = [&](const PlaneStatistics& statistics) {
    return !small || may_beat(statistics, stored_bits);
  };
  const PlaneStatistics literal_counts = count_literals(bytes, size);
  // Planned in place: a block is about a kilobyte.
  DynamicBlock literals;
  const bool literals_planned =
      worth_coding(literal_counts, size, stored_bits) && may_win(literal_counts);
  if (literals_planned) plan_block(literal_counts, literals);
  DynamicBlock runs;
  bool runs_planned = false;
  if (count_repeats(bytes, size) * kRunsWorthTrying >= size) {
    const PlaneStatistics token_counts = count_tokens(bytes, size, literal_counts.present);
    runs_planned = may_win(token_counts);
    if (runs_planned) plan_block(token_counts, runs);
  }
  const bool use_runs = runs_planned && (!literals_planned || runs.bits < literals.bits);
  const std::uint64_t dynamic_bits =
      use_runs ? runs.bits : literals_planned ? literals.bits : stored_bits;
  if (dynamic_bits >= stored_bits) {
    write_stored(out, bytes, size);
  } else {
    write_dynamic(out, use_runs ? runs : literals, bytes, size, use_runs);
  }
}

}  // namespace

std::uint32_t adler32(std::span<const std::uint8_t> data) {
#if defined(__SSE2__)
  // RFC 1950 §8.2 over 16 bytes a step (SSE2 is part of x86-64): the byte sum
  // by psadbw, the sum of running sums by pmaddwd with weights 16..1, plus 16
  // times the byte sum before each step. Integer arithmetic mod 2^32 in any
  // order: exact as long as each block's totals stay below 2^32, which zlib's
  // NMAX (5552 bytes, 347 steps) ensures before each reduction mod 65521.
  constexpr std::uint32_t kBase = 65521;
  constexpr std::size_t kBlockBytes = 5552;
  std::uint32_t a = 1;
  std::uint32_t b = 0;
  const std::uint8_t* byte = data.data();
  std::size_t left = data.size();
  const __m128i zero = _mm_setzero_si128();
  const __m128i weights_low = _mm_setr_epi16(16, 15, 14, 13, 12, 11, 10, 9);
  const __m128i weights_high = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
  using detail::lane_sum;
  while (left > 0) {
    const std::size_t block = std::min(left, kBlockBytes);
    const std::size_t steps = block / 16;
    __m128i sums = zero;          // byte sums, in two 64-bit lanes
    __m128i sums_before = zero;   // sum over the steps of `sums` before each
    __m128i weighted = zero;      // sum of (16 - j) x byte j of each step
    for (std::size_t step = 0; step < steps; ++step, byte += 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(byte));
      sums_before = _mm_add_epi32(sums_before, sums);
      sums = _mm_add_epi32(sums, _mm_sad_epu8(v, zero));
      weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpacklo_epi8(v, zero), weights_low));
      weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpackhi_epi8(v, zero), weights_high));
    }
    b += static_cast<std::uint32_t>(16 * steps) * a + 16 * lane_sum(sums_before) + lane_sum(weighted);
    a += lane_sum(sums);
    for (std::size_t i = 16 * steps; i < block; ++i) {
      a += *byte++;
      b += a;
    }
    a %= kBase;
    b %= kBase;
    left -= block;
  }
  return b << 16 | a;
#else
  return static_cast<std::uint32_t>(adler32_z(1, data.data(), data.size()));
#endif
}

std::size_t deflate_planes_bound(std::size_t size, std::size_t plane_size) {
  // zlib header, Adler-32, the final block and alignment, BitWriter's spare word.
  std::size_t bound = 2 + 4 + 4 + 8;
  for (std::size_t start = 0; start < size; start += plane_size) {
    bound += stored_blocks(std::min(plane_size, size - start)) * kStoredBlockOverhead;
  }
  return bound + size;
}

std::size_t deflate_planes(std::span<const std::uint8_t> data, std::size_t plane_size,
                           std::span<std::uint8_t> out) {
  if (plane_size == 0 && !data.empty()) plane_size = data.size();
  BitWriter bits(out.data());
  // CMF: deflate with a 32 KiB window; FLG: no dictionary, check bits (RFC 1950).
  bits.put(0x78, 8);
  bits.put(0x01, 8);
  for (std::size_t start = 0; start < data.size(); start += plane_size) {
    write_plane(bits, data.data() + start, std::min(plane_size, data.size() - start));
  }
  // The last block: fixed Huffman with only its end-of-block code (7 zero bits).
  bits.put(1 | (1 << 1), 3);
  bits.put(0, 7);
  bits.align();
  const std::uint32_t adler = adler32(data);
  const std::array<std::uint8_t, 4> trailer = {
      static_cast<std::uint8_t>(adler >> 24), static_cast<std::uint8_t>(adler >> 16),
      static_cast<std::uint8_t>(adler >> 8), static_cast<std::uint8_t>(adler)};
  bits.bytes(trailer.data(), trailer.size());
  return static_cast<std::size_t>(bits.position() - out.data());
}

void shuffle_doubles(const double* values, std::size_t count, std::size_t elements,
                     std::uint8_t* out) {
  constexpr std::size_t kBytes = sizeof(double);
  constexpr std::array<std::size_t, 4> kRowsOf4x4Swap = {0, 1, 2, 3};
  constexpr std::array<std::size_t, 4> kRowsOf2x2Swap = {0, 1, 4, 5};
  constexpr std::array<std::size_t, 4> kRowsOf1x1Swap = {0, 2, 4, 6};
  if (elements == 0) return;
  const auto* in = reinterpret_cast<const std::uint8_t*>(values);
  std::size_t i = 0;
#if defined(__SSE2__)
  // Sixteen doubles as eight vectors, byte b of double e at bit string
  // [e3 e2 e1 | e0 b2 b1 b0] (vector | byte in it). Interleaving the bytes of
  // vectors v and v + 4 (punpck{l,h}bw) into vectors 2v and 2v + 1 rotates that
  // string left by one bit; four rounds give [b2 b1 b0 | e3 e2 e1 e0]: vector j
  // is byte j of the sixteen.
  constexpr std::size_t kVectors = 8;
  for (; i + 16 <= count; i += 16) {
    // Plain arrays: GCC warns that std::array<__m128i> ignores the type's
    // attributes (-Wignored-attributes).
    __m128i x[kVectors];
    for (std::size_t v = 0; v < kVectors; ++v) {
      x[v] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i * kBytes + 16 * v));
    }
    for (int round = 0; round < 4; ++round) {
      __m128i y[kVectors];
      for (std::size_t v = 0; v < kVectors / 2; ++v) {
        y[2 * v] = _mm_unpacklo_epi8(x[v], x[v + kVectors / 2]);
        y[2 * v + 1] = _mm_unpackhi_epi8(x[v], x[v + kVectors / 2]);
      }
      for (std::size_t v = 0; v < kVectors; ++v) x[v] = y[v];
    }
    for (std::size_t j = 0; j < kBytes; ++j) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + j * elements + i), x[j]);
    }
  }
#endif
  for (; i + kBytes <= count; i += kBytes) {
    // Eight doubles as an 8x8 byte matrix, one row each, transposed by swapping
    // 4x4, 2x2 and 1x1 blocks across the diagonal: row j is then byte j of all.
    std::array<std::uint64_t, kBytes> x;
    std::memcpy(x.data(), in + i * kBytes, sizeof(x));
    for (std::size_t r : kRowsOf4x4Swap) {
      const std::uint64_t t = ((x[r] >> 32) ^ x[r + 4]) & 0x00000000FFFFFFFFull;
      x[r + 4] ^= t;
      x[r] ^= t << 32;
    }
    for (std::size_t r : kRowsOf2x2Swap) {
      const std::uint64_t t = ((x[r] >> 16) ^ x[r + 2]) & 0x0000FFFF0000FFFFull;
      x[r + 2] ^= t;
      x[r] ^= t << 16;
    }
    for (std::size_t r : kRowsOf1x1Swap) {
      const std::uint64_t t = ((x[r] >> 8) ^ x[r + 1]) & 0x00FF00FF00FF00FFull;
      x[r + 1] ^= t;
      x[r] ^= t << 8;
    }
    for (std::size_t j = 0; j < kBytes; ++j) std::memcpy(out + j * elements + i, &x[j], kBytes);
  }
  for (; i < count; ++i) {
    for (std::size_t j = 0; j < kBytes; ++j) out[j * elements + i] = in[i * kBytes + j];
  }
  for (std::size_t j = 0; j < kBytes; ++j) {
    std::memset(out + j * elements + count, 0, elements - count);
  }
}

}  // namespace quadsim::io
