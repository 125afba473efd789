// The reference of PlaneDeflateByteIdentity (test_plane_deflate.cpp): the chunk
// encoder exactly as lib/io/src/plane_deflate.cpp had it at commit 1ee4c7c, before
// its per-plane costs were cut for short runs (issue 11). The library's encoder
// must keep writing these bytes for every input; this copy is never changed but
// to follow a deliberate change of the format.
#include "plane_deflate_reference.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>

namespace quadsim::io::reference {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the shuffle reads doubles as their IEEE_F64LE file bytes");

// RFC 1951 §3.2.5–3.2.7.
constexpr unsigned kMaxCodeBits = 15;
constexpr unsigned kMaxCodeLengthCodeBits = 7;
constexpr std::size_t kLiteralLengthSymbols = 286;  // 0..255 bytes, 256 end, 257..285 lengths
constexpr std::size_t kEndOfBlock = 256;
constexpr std::size_t kDistanceCodes = 2;  // code 0 (distance 1) is the only one used
constexpr std::size_t kCodeLengthSymbols = 19;
constexpr std::size_t kMinRun = 3;
constexpr std::size_t kMaxRun = 258;
constexpr std::size_t kMaxStoredBlock = 65535;
// Per stored block: up to 2 bytes for its 3 header bits and the byte alignment,
// then LEN and NLEN.
constexpr std::size_t kStoredBlockOverhead = 2 + 4;

constexpr std::array<std::uint8_t, kCodeLengthSymbols> kCodeLengthOrder = {
    16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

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

/// A Huffman code's lengths, and the bits it codes its symbols' frequencies in.
template <std::size_t N>
struct HuffmanCode {
  std::array<std::uint8_t, N> lengths{};
  std::uint64_t coded_bits = 0;  // sum of frequency x length
};

/// A Huffman code of `frequencies` limited to `limit` bits; unused symbols get
/// length 0. At least two symbols get a code, so that the code is complete
/// (inflate refuses incomplete code-length codes).
template <std::size_t N>
HuffmanCode<N> huffman_code(const std::array<std::uint32_t, N>& frequencies, unsigned limit) {
  // Sort keys: weight above, symbol below (ties by symbol, so the code is
  // deterministic). Weights are 32-bit, symbols under 2^16.
  std::array<std::uint64_t, N> leaves;
  std::size_t n = 0;
  for (std::size_t s = 0; s < N; ++s) {
    if (frequencies[s] > 0) leaves[n++] = (std::uint64_t{frequencies[s]} << 16) | s;
  }
  for (std::size_t s = 0; n < 2 && s < N; ++s) {
    if (frequencies[s] == 0) leaves[n++] = s;
  }
  std::sort(leaves.begin(), leaves.begin() + static_cast<std::ptrdiff_t>(n));

  // Moffat and Katajainen's in-place minimum-redundancy code ("In-place
  // calculation of minimum-redundancy codes", 1995): weights sorted ascending
  // in, code lengths out, longest first.
  std::array<std::uint64_t, N> a{};
  for (std::size_t i = 0; i < n; ++i) a[i] = leaves[i] >> 16;
  a[0] += a[1];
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

  // The rarest symbols get the longest codes. The coded size is summed over
  // the leaves rather than all N symbols.
  HuffmanCode<N> code;
  std::size_t i = 0;
  for (std::size_t length = limit; length > 0; --length) {
    for (std::size_t k = 0; k < count_of_length[length]; ++k, ++i) {
      code.lengths[leaves[i] & 0xFFFF] = static_cast<std::uint8_t>(length);
      code.coded_bits += (leaves[i] >> 16) * length;
    }
  }
  return code;
}

/// Canonical codes of `lengths` (RFC 1951 §3.2.2), bit-reversed for LSB-first output.
template <std::size_t N>
std::array<std::uint16_t, N> canonical_codes(const std::array<std::uint8_t, N>& lengths) {
  std::array<std::uint16_t, kMaxCodeBits + 2> count{}, next{};
  for (std::uint8_t length : lengths) ++count[length];
  count[0] = 0;
  std::uint16_t code = 0;
  for (std::size_t bits = 1; bits <= kMaxCodeBits; ++bits) {
    code = static_cast<std::uint16_t>((code + count[bits - 1]) << 1);
    next[bits] = code;
  }
  std::array<std::uint16_t, N> codes{};
  for (std::size_t s = 0; s < N; ++s) {
    const unsigned length = lengths[s];
    if (length == 0) continue;
    unsigned value = next[length]++;
    unsigned reversed = 0;
    for (unsigned b = 0; b < length; ++b, value >>= 1) reversed = (reversed << 1) | (value & 1u);
    codes[s] = static_cast<std::uint16_t>(reversed);
  }
  return codes;
}

/// The code lengths of both alphabets, run-length coded with symbols 16–18.
struct CodeLengthTokens {
  struct Token {
    std::uint8_t symbol;
    std::uint8_t extra;
  };
  std::array<Token, kLiteralLengthSymbols + kDistanceCodes> tokens{};
  std::size_t size = 0;

  void add(std::uint8_t symbol, std::uint8_t extra = 0) { tokens[size++] = {symbol, extra}; }
};

constexpr std::array<std::uint8_t, kCodeLengthSymbols> kCodeLengthExtraBits = {
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 3, 7};

CodeLengthTokens run_length_code(const std::uint8_t* lengths, std::size_t size) {
  CodeLengthTokens out;
  std::size_t i = 0;
  while (i < size) {
    const std::uint8_t length = lengths[i];
    std::size_t run = 1;
    while (i + run < size && lengths[i + run] == length) ++run;
    i += run;
    if (length == 0) {
      for (; run >= 11; run -= std::min<std::size_t>(run, 138)) {
        out.add(18, static_cast<std::uint8_t>(std::min<std::size_t>(run, 138) - 11));
      }
      if (run >= 3) {
        out.add(17, static_cast<std::uint8_t>(run - 3));
        run = 0;
      }
    } else {
      out.add(length);
      --run;
      for (; run >= 3; run -= std::min<std::size_t>(run, 6)) {
        out.add(16, static_cast<std::uint8_t>(std::min<std::size_t>(run, 6) - 3));
      }
    }
    for (; run > 0; --run) out.add(length);
  }
  return out;
}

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

/// Symbol counts of one plane's tokens.
struct PlaneStatistics {
  std::array<std::uint32_t, kLiteralLengthSymbols> frequencies{};
  std::uint64_t extra_bits = 0;  // of the run lengths
  std::uint64_t runs = 0;
};

/// Literals only: a plain byte histogram, four interleaved so that repeated
/// bytes do not wait on each other's increments.
PlaneStatistics count_literals(const std::uint8_t* bytes, std::size_t size) {
  std::array<std::array<std::uint32_t, 256>, 4> partial{};
  std::size_t i = 0;
  for (; i + 4 <= size; i += 4) {
    ++partial[0][bytes[i]];
    ++partial[1][bytes[i + 1]];
    ++partial[2][bytes[i + 2]];
    ++partial[3][bytes[i + 3]];
  }
  for (; i < size; ++i) ++partial[0][bytes[i]];
  PlaneStatistics statistics;
  for (std::size_t b = 0; b < 256; ++b) {
    statistics.frequencies[b] = partial[0][b] + partial[1][b] + partial[2][b] + partial[3][b];
  }
  return statistics;
}

/// n H: the fewest bits any code of single bytes needs for these counts.
double entropy_bits(const PlaneStatistics& statistics, std::size_t size) {
  double sum = 0.0;
  for (std::size_t b = 0; b < 256; ++b) {
    const auto count = static_cast<double>(statistics.frequencies[b]);
    if (count > 0) sum += count * std::log2(count);
  }
  const auto n = static_cast<double>(size);
  return n * std::log2(n) - sum;
}

PlaneStatistics count_tokens(const std::uint8_t* bytes, std::size_t size) {
  PlaneStatistics statistics;
  for_each_token(
      bytes, size, [&](std::uint8_t byte) { ++statistics.frequencies[byte]; },
      [&](std::size_t length) {
        const LengthCode& code = kLengthCodes[length];
        ++statistics.frequencies[code.symbol];
        statistics.extra_bits += code.extra_bits;
        ++statistics.runs;
      });
  return statistics;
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
struct DynamicBlock {
  std::array<std::uint8_t, kLiteralLengthSymbols> lengths{};
  std::size_t literal_codes = 0;  // HLIT + 257
  CodeLengthTokens tokens;
  std::array<std::uint8_t, kCodeLengthSymbols> token_lengths{};
  std::size_t code_length_codes = 0;  // HCLEN + 4
  std::uint64_t bits = 0;             // the whole block, header included
};

DynamicBlock plan_block(PlaneStatistics statistics) {
  DynamicBlock block;
  statistics.frequencies[kEndOfBlock] = 1;
  const HuffmanCode<kLiteralLengthSymbols> code =
      huffman_code(statistics.frequencies, kMaxCodeBits);
  block.lengths = code.lengths;
  block.literal_codes = kLiteralLengthSymbols;
  // At least 257: the end of block has a code.
  while (block.lengths[block.literal_codes - 1] == 0) --block.literal_codes;
  std::array<std::uint8_t, kLiteralLengthSymbols + kDistanceCodes> all_lengths{};
  std::copy_n(block.lengths.begin(), block.literal_codes, all_lengths.begin());
  all_lengths[block.literal_codes] = 1;  // distance codes 0 and 1, one bit each
  all_lengths[block.literal_codes + 1] = 1;
  block.tokens = run_length_code(all_lengths.data(), block.literal_codes + kDistanceCodes);

  std::array<std::uint32_t, kCodeLengthSymbols> token_frequencies{};
  for (std::size_t t = 0; t < block.tokens.size; ++t) ++token_frequencies[block.tokens.tokens[t].symbol];
  const HuffmanCode<kCodeLengthSymbols> token_code =
      huffman_code(token_frequencies, kMaxCodeLengthCodeBits);
  block.token_lengths = token_code.lengths;
  block.code_length_codes = kCodeLengthSymbols;
  while (block.code_length_codes > 4 &&
         block.token_lengths[kCodeLengthOrder[block.code_length_codes - 1]] == 0) {
    --block.code_length_codes;
  }

  block.bits = 3 + 5 + 5 + 4 + 3 * block.code_length_codes + token_code.coded_bits;
  for (std::size_t symbol = 16; symbol < kCodeLengthSymbols; ++symbol) {
    block.bits += std::uint64_t{token_frequencies[symbol]} * kCodeLengthExtraBits[symbol];
  }
  block.bits += code.coded_bits;
  block.bits += statistics.extra_bits + statistics.runs;  // a run's distance code is one bit
  return block;
}

void write_dynamic(BitWriter& out, const DynamicBlock& block, const std::uint8_t* bytes,
                   std::size_t size, bool code_runs) {
  const auto& lengths = block.lengths;
  const auto codes = canonical_codes(lengths);
  const auto token_codes = canonical_codes(block.token_lengths);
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
  const PlaneStatistics literal_counts = count_literals(bytes, size);
  std::optional<DynamicBlock> literals;
  // No literal code beats Shannon's bound, so a plane within 2 % of 8 bits a byte
  // (the low mantissa bytes) is stored without building one: its code table
  // would cost about what it saves.
  constexpr double kWorthCoding = 0.98;
  if (entropy_bits(literal_counts, size) < kWorthCoding * static_cast<double>(stored_bits)) {
    literals = plan_block(literal_counts);
  }
  std::optional<DynamicBlock> runs;
  if (count_repeats(bytes, size) * kRunsWorthTrying >= size) {
    runs = plan_block(count_tokens(bytes, size));
  }
  const bool use_runs = runs && (!literals || runs->bits < literals->bits);
  const std::uint64_t dynamic_bits =
      use_runs ? runs->bits : literals ? literals->bits : stored_bits;
  if (dynamic_bits >= stored_bits) {
    write_stored(out, bytes, size);
  } else {
    write_dynamic(out, use_runs ? *runs : *literals, bytes, size, use_runs);
  }
}

}  // namespace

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
  const auto adler = static_cast<std::uint32_t>(adler32_z(1, data.data(), data.size()));
  const std::array<std::uint8_t, 4> trailer = {
      static_cast<std::uint8_t>(adler >> 24), static_cast<std::uint8_t>(adler >> 16),
      static_cast<std::uint8_t>(adler >> 8), static_cast<std::uint8_t>(adler)};
  bits.bytes(trailer.data(), trailer.size());
  return static_cast<std::size_t>(bits.position() - out.data());
}

}  // namespace quadsim::io::reference
