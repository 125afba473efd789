// The trajectory chunk encoder (plane_deflate.hpp): its zlib streams must decode
// with zlib's own inflate to exactly the input, within the promised bound, be
// byte for byte what the encoder has always written (pinned by digests), and its
// shuffle must be HDF5's.
#include "quadsim/io/plane_deflate.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>


namespace quadsim::io {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes compress(const Bytes& data, std::size_t plane_size) {
  Bytes out(deflate_planes_bound(data.size(), plane_size));
  const std::size_t size = deflate_planes(data, plane_size, out);
  EXPECT_LE(size, out.size());
  out.resize(size);
  return out;
}

/// zlib's inflate of `stream`, which must be one complete zlib stream.
Bytes inflate_all(const Bytes& stream, std::size_t expected_size) {
  Bytes out(expected_size + 1);  // room for one byte too many, to catch it
  uLongf size = static_cast<uLongf>(out.size());
  const int status = uncompress(out.data(), &size, stream.data(), static_cast<uLong>(stream.size()));
  EXPECT_EQ(status, Z_OK) << "zlib's uncompress refused the stream";
  out.resize(size);
  return out;
}

void expect_round_trip(const Bytes& data, std::size_t plane_size) {
  const Bytes stream = compress(data, plane_size);
  EXPECT_EQ(inflate_all(stream, data.size()), data);
}

Bytes random_bytes(std::size_t size, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes data(size);
  for (std::uint8_t& b : data) b = static_cast<std::uint8_t>(byte(random));
  return data;
}

TEST(PlaneDeflate, EmptyInputIsAValidEmptyStream) {
  expect_round_trip({}, 0);
  expect_round_trip({}, 100);
}

TEST(PlaneDeflate, SingleBytes) {
  for (int value : {0, 1, 127, 255}) expect_round_trip({static_cast<std::uint8_t>(value)}, 1);
}

TEST(PlaneDeflate, NoiseIsStoredInBlocksOfAtMost65535Bytes) {
  // One 200000-byte plane needs four stored blocks; the output is the input plus
  // a few bytes of headers, and no bigger than the bound.
  const Bytes data = random_bytes(200000, 1);
  const Bytes stream = compress(data, data.size());
  EXPECT_EQ(inflate_all(stream, data.size()), data);
  EXPECT_LE(stream.size(), data.size() + 4 * 6 + 18);
}

TEST(PlaneDeflate, ConstantPlanesBecomeRunsOfMaximalMatches) {
  const Bytes zeros(300000, 0);
  const Bytes stream = compress(zeros, 100000);
  EXPECT_EQ(inflate_all(stream, zeros.size()), zeros);
  // 258 bytes a match at a few bits each: well over 300:1.
  EXPECT_LT(stream.size(), zeros.size() / 300);
}

TEST(PlaneDeflate, EveryRunLengthSplitsIntoValidMatches) {
  // Runs of 1..700 bytes cover the 3..258 match lengths, the 259..261 splits that
  // must not leave a remainder of 1 or 2, and several matches in a row.
  Bytes data;
  for (std::size_t run = 1; run <= 700; ++run) data.insert(data.end(), run, static_cast<std::uint8_t>(run % 7));
  expect_round_trip(data, data.size());
  expect_round_trip(data, 4099);  // planes cutting runs
}

TEST(PlaneDeflate, FewValuedPlanesAreHuffmanCoded) {
  std::mt19937 random(2);
  std::discrete_distribution<int> skewed({60, 20, 10, 5, 3, 2});
  Bytes data(50000);
  for (std::uint8_t& b : data) b = static_cast<std::uint8_t>(0x40 + skewed(random));
  const Bytes stream = compress(data, data.size());
  EXPECT_EQ(inflate_all(stream, data.size()), data);
  // About 1.7 bits of entropy a byte: at least 4:1.
  EXPECT_LT(stream.size(), data.size() / 4);
}

TEST(PlaneDeflate, CodesLongerThan15BitsAreLimited) {
  // Fibonacci frequencies give an unlimited Huffman code 24 bits deep; deflate
  // allows 15. Shuffled so that the plane is all literals, no runs.
  Bytes data;
  std::uint64_t previous = 1;
  std::uint64_t current = 1;
  for (int symbol = 0; symbol < 25; ++symbol) {
    data.insert(data.end(), current, static_cast<std::uint8_t>(symbol * 10));
    const std::uint64_t next = previous + current;
    previous = current;
    current = next;
  }
  std::shuffle(data.begin(), data.end(), std::mt19937(3));
  expect_round_trip(data, data.size());
}

TEST(PlaneDeflate, PlanesOfEveryKindInOneStream) {
  // Eight planes as a shuffled chunk has them: runs, few values, noise, and a
  // last plane shorter than the others.
  Bytes data(8 * 5000 - 123);
  const Bytes noise = random_bytes(data.size(), 4);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const std::size_t plane = i / 5000;
    data[i] = plane < 2 ? static_cast<std::uint8_t>(i / 900) : plane < 4 ? noise[i] % 3 : noise[i];
  }
  expect_round_trip(data, 5000);
}

TEST(PlaneDeflate, ShuffledTrajectoryLikeDoublesRoundTrip) {
  constexpr std::size_t kRows = 3751;
  constexpr std::size_t kColumns = 12;
  std::vector<double> values(kRows * kColumns);
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = (i % kColumns < 3) ? 0.0 : std::sin(1e-3 * static_cast<double>(i / kColumns) + static_cast<double>(i % kColumns));
  }
  Bytes shuffled(values.size() * sizeof(double));
  shuffle_doubles(values.data(), values.size(), values.size(), shuffled.data());
  const Bytes stream = compress(shuffled, values.size());
  EXPECT_EQ(inflate_all(stream, shuffled.size()), shuffled);
  EXPECT_LT(stream.size(), shuffled.size());
}

// ---------------------------------------------------------------------------
// Byte identity: result files must not change with the encoder's speed-ups.
// Each test feeds the encoder thousands of planes and pins the
// CRC-32 of all its streams. The digests are those of the encoder before the
// speed-ups (1ee4c7c), which the encoder since gives too; an intended change of
// the output must say so and take new ones. The inputs come from std::mt19937's
// raw output and integer or basic floating-point arithmetic only, which the
// standard fixes, so that no digest depends on the library's distributions or on libm.

/// Draws from std::mt19937's raw output.
class Draws {
 public:
  explicit Draws(unsigned seed) : engine_(seed) {}
  std::uint32_t next() { return static_cast<std::uint32_t>(engine_()); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(next() >> 24); }
  std::size_t below(std::size_t n) { return next() % n; }
  double unit() { return next() * 0x1p-32; }
  /// Failures before the first success, each trial succeeding with probability p.
  std::size_t geometric(double p) {
    std::size_t failures = 0;
    while (unit() >= p) ++failures;
    return failures;
  }
  void shuffle(Bytes& bytes) {  // Fisher-Yates
    for (std::size_t i = bytes.size(); i > 1; --i) std::swap(bytes[i - 1], bytes[below(i)]);
  }

 private:
  std::mt19937 engine_;
};

/// One plane of `size` bytes of a kind the trajectory has, or an edge case of
/// the encoder's decisions.
enum class PlaneKind {
  noise,          // uniform bytes: stored, or near the entropy cut
  constant,       // one run
  padded,         // a few values, then zeros to the end (an edge chunk)
  runs,           // runs of random lengths and values
  skewed,         // few values, geometric frequencies
  alphabet,       // uniform over k values, k = 1..256 (the entropy cut's neighbourhood)
  fibonacci,      // frequencies that need the 15-bit length limit
  kinds
};

Bytes make_plane(PlaneKind kind, std::size_t size, Draws& draws) {
  Bytes plane(size);
  switch (kind) {
    case PlaneKind::noise:
      for (std::uint8_t& b : plane) b = draws.byte();
      break;
    case PlaneKind::constant:
      std::fill(plane.begin(), plane.end(), draws.byte());
      break;
    case PlaneKind::padded: {
      const std::size_t filled = draws.below(size + 1);
      const std::size_t values = 1 + draws.byte();
      for (std::size_t i = 0; i < filled; ++i) {
        plane[i] = static_cast<std::uint8_t>(0x3F + draws.below(values));
      }
      break;
    }
    case PlaneKind::runs: {
      const double p = 1.0 / static_cast<double>(1 + draws.below(400));
      for (std::size_t i = 0; i < size;) {
        const std::size_t end = std::min(size, i + 1 + draws.geometric(p));
        std::fill(plane.begin() + static_cast<std::ptrdiff_t>(i),
                  plane.begin() + static_cast<std::ptrdiff_t>(end),
                  static_cast<std::uint8_t>(draws.byte() % 7));
        i = end;
      }
      break;
    }
    case PlaneKind::skewed: {
      const double p = 0.1 + 0.8 * draws.unit();
      for (std::uint8_t& b : plane) b = static_cast<std::uint8_t>(0x40 + draws.geometric(p));
      break;
    }
    case PlaneKind::alphabet: {
      const std::size_t k = 1 + draws.byte();
      const std::size_t offset = draws.byte();
      for (std::uint8_t& b : plane) b = static_cast<std::uint8_t>(offset + draws.below(k));
      break;
    }
    case PlaneKind::fibonacci: {
      std::uint64_t previous = 1;
      std::uint64_t current = 1;
      std::size_t i = 0;
      for (int symbol = 0; i < size; ++symbol) {
        for (std::uint64_t r = 0; r < current && i < size; ++r) {
          plane[i++] = static_cast<std::uint8_t>(symbol * 7);
        }
        const std::uint64_t next = previous + current;
        previous = current;
        current = next;
      }
      draws.shuffle(plane);
      break;
    }
    case PlaneKind::kinds:
      break;
  }
  return plane;
}

/// The CRC-32 of the streams of a test's inputs, each also inflated back by zlib.
class StreamDigest {
 public:
  void add(const Bytes& data, std::size_t plane_size) {
    const Bytes stream = compress(data, plane_size);
    EXPECT_EQ(inflate_all(stream, data.size()), data)
        << data.size() << " bytes in planes of " << plane_size;
    crc_ = crc32_z(crc_, stream.data(), stream.size());
    ++streams_;
  }
  void expect(uLong digest, std::size_t streams) const {
    EXPECT_EQ(streams_, streams);
    EXPECT_EQ(crc_, digest) << "the encoder's output changed (" << streams_ << " streams)";
  }

 private:
  uLong crc_ = crc32_z(0, nullptr, 0);
  std::size_t streams_ = 0;
};

TEST(PlaneDeflateByteIdentity, EveryKindOfSinglePlaneUpTo300Bytes) {
  // A short run's chunks: 11 rows x width 1..18 gives planes of 11..198 bytes.
  Draws draws(11);
  StreamDigest digest;
  for (int kind = 0; kind < static_cast<int>(PlaneKind::kinds); ++kind) {
    for (std::size_t size = 0; size <= 300; ++size) {
      for (int draw = 0; draw < 4; ++draw) {
        digest.add(make_plane(static_cast<PlaneKind>(kind), size, draws), size);
      }
    }
  }
  digest.expect(0x643BBFADu, 7 * 301 * 4);
}

TEST(PlaneDeflateByteIdentity, EveryKindOfPlaneFrom300To1100Bytes) {
  // Across 1 KiB, where the encoder stops treating planes as small.
  Draws draws(15);
  StreamDigest digest;
  for (int kind = 0; kind < static_cast<int>(PlaneKind::kinds); ++kind) {
    for (std::size_t size = 301; size <= 1100; ++size) {
      digest.add(make_plane(static_cast<PlaneKind>(kind), size, draws), size);
    }
  }
  digest.expect(0x063EA4F1u, 7 * 800);
}

TEST(PlaneDeflateByteIdentity, EveryKindOfPlaneAroundTheStoredBlockLimit) {
  // Sizes across 65535 (one stored block more), and a spread of sizes up to 70000.
  std::vector<std::size_t> sizes = {1000, 2047, 2048, 4096, 8191, 36864, 65533, 65534, 65535,
                                    65536, 65537, 65540, 70000, 131070, 131071, 131072};
  Draws draws(12);
  for (int i = 0; i < 40; ++i) sizes.push_back(300 + draws.below(69700));
  StreamDigest digest;
  for (const std::size_t size : sizes) {
    for (int kind = 0; kind < static_cast<int>(PlaneKind::kinds); ++kind) {
      digest.add(make_plane(static_cast<PlaneKind>(kind), size, draws), size);
    }
  }
  digest.expect(0x43FFE649u, 56 * 7);
}

TEST(PlaneDeflateByteIdentity, StreamsOfPlanesOfMixedKinds) {
  // Several planes a stream, the last one shorter, kinds drawn at random.
  Draws draws(13);
  StreamDigest digest;
  for (int stream = 0; stream < 300; ++stream) {
    const std::size_t plane_size = stream < 150 ? 1 + draws.below(300) : 1 + draws.below(20000);
    const std::size_t planes = 1 + draws.below(9);
    Bytes data;
    for (std::size_t p = 0; p < planes; ++p) {
      const auto kind = static_cast<PlaneKind>(draws.below(static_cast<std::size_t>(PlaneKind::kinds)));
      const std::size_t size = p + 1 < planes ? plane_size : 1 + draws.below(plane_size);
      const Bytes plane = make_plane(kind, size, draws);
      data.insert(data.end(), plane.begin(), plane.end());
    }
    digest.add(data, plane_size);
  }
  digest.expect(0x094E37E3u, 300);
}

TEST(PlaneDeflateByteIdentity, ShuffledChunksOfTrajectoryLikeColumns) {
  // Chunks as the writer makes them: rows x width doubles of smooth signals
  // (polynomials of t, so that libm is not involved), zeros and noise, shuffled
  // into eight planes, edge chunks padded with zeros.
  Draws draws(14);
  StreamDigest digest;
  for (const std::size_t chunk_rows : {1, 2, 11, 101, 501, 2048}) {
    for (const std::size_t width : {1, 4, 6, 12, 18}) {
      for (const std::size_t rows : {chunk_rows, (chunk_rows + 1) / 2}) {
        std::vector<double> values(rows * width);
        for (std::size_t i = 0; i < values.size(); ++i) {
          const std::size_t column = i % width;
          const double t = 1e-3 * static_cast<double>(i / width);
          const double x = t + static_cast<double>(column);
          values[i] = column == 0 ? t
                      : column % 3 == 1 ? x - x * x * x / 6.0 + x * x * x * x * x / 120.0
                      : column % 3 == 2 ? 0.0
                                        : 1e-3 * (draws.unit() - 0.5);
        }
        const std::size_t elements = chunk_rows * width;
        Bytes shuffled(elements * sizeof(double));
        shuffle_doubles(values.data(), values.size(), elements, shuffled.data());
        digest.add(shuffled, elements);
      }
    }
  }
  digest.expect(0x0D373F24u, 6 * 5 * 2);
}

/// HDF5's shuffle, byte by byte: byte j of element i at j * elements + i.
Bytes reference_shuffle(const std::vector<double>& values, std::size_t count, std::size_t elements) {
  Bytes out(elements * sizeof(double), 0);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint8_t bytes[sizeof(double)];
    std::memcpy(bytes, &values[i], sizeof(double));
    for (std::size_t j = 0; j < sizeof(double); ++j) out[j * elements + i] = bytes[j];
  }
  return out;
}

TEST(ShuffleDoubles, MatchesHdf5sByteShuffleWithZeroPadding) {
  std::mt19937_64 random(5);
  std::vector<double> values(1000);
  for (double& v : values) {
    const std::uint64_t bits = random();
    std::memcpy(&v, &bits, sizeof(v));
  }
  // Counts below, at and past multiples of the 8-element transpose; padded edges.
  for (const auto& [count, elements] : std::vector<std::pair<std::size_t, std::size_t>>{
           {0, 0}, {0, 5}, {1, 1}, {7, 7}, {8, 8}, {9, 9}, {15, 40}, {16, 16}, {999, 1000}, {1000, 1000}}) {
    SCOPED_TRACE(::testing::Message() << count << " of " << elements);
    Bytes out(elements * sizeof(double), 0xAB);  // stale bytes must all be overwritten
    shuffle_doubles(values.data(), count, elements, out.data());
    EXPECT_EQ(out, reference_shuffle(values, count, elements));
  }
}

TEST(Adler32, EqualsZlibsAcrossItsReductionBlocksAndStepTails) {
  // Sizes around the 16-byte steps and the 5552-byte blocks between reductions,
  // all-0xff bytes (the largest sums) as well as noise.
  for (const std::size_t size : {0U, 1U, 15U, 16U, 17U, 31U, 5551U, 5552U, 5553U, 11104U,
                                 11121U, 100003U}) {
    for (const bool ones : {false, true}) {
      SCOPED_TRACE(::testing::Message() << size << " bytes" << (ones ? " of 0xff" : ""));
      const Bytes data = ones ? Bytes(size, 0xFF) : random_bytes(size, 9);
      EXPECT_EQ(adler32(data), adler32_z(1, data.data(), data.size()));
    }
  }
}

}  // namespace
}  // namespace quadsim::io
