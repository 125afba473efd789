// Random streams (SPEC §12.1): the generator's published vectors, the key hash,
// and the properties the rest of quadsim relies on (determinism, independence of
// streams, the ranges and moments of uniform() and normal()).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "quadsim/core/random.hpp"
#include "quadsim/core/sensor.hpp"

namespace quadsim {
namespace {

TEST(Random, SplitMix64FromStateZeroGivesTheReferenceSequence) {
  RandomStream stream = RandomStream::from_state(0);
  EXPECT_EQ(stream.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(stream.next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(stream.next(), 0x06c45d188009454fULL);
}

TEST(Random, Fnv1a64ReferenceValues) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  static_assert(fnv1a64("") == 0xcbf29ce484222325ULL);
}

TEST(Random, StreamStateIsSeedXorKeyHash) {
  // GIVEN seed 7 and key "sensors.x" WHEN both ways of building the stream are used
  RandomStream by_key(7, "sensors.x");
  RandomStream by_state = RandomStream::from_state(7 ^ fnv1a64("sensors.x"));
  // THEN they draw the same sequence
  for (int i = 0; i < 16; ++i) EXPECT_EQ(by_key.next(), by_state.next());
}

TEST(Random, SameSeedAndKeyRepeatOtherKeysOrSeedsDiffer) {
  RandomStream a(1, "disturbance.x.spectrum.0"), b(1, "disturbance.x.spectrum.0");
  RandomStream other_key(1, "disturbance.y.spectrum.0"), other_seed(2, "disturbance.x.spectrum.0");
  int equal_other_key = 0, equal_other_seed = 0;
  for (int i = 0; i < 64; ++i) {
    const std::uint64_t value = a.next();
    EXPECT_EQ(value, b.next());
    equal_other_key += value == other_key.next();
    equal_other_seed += value == other_seed.next();
  }
  EXPECT_EQ(equal_other_key, 0);
  EXPECT_EQ(equal_other_seed, 0);
}

TEST(Random, UniformIsTheTop53BitsScaled) {
  RandomStream raw = RandomStream::from_state(0), stream = RandomStream::from_state(0);
  for (int i = 0; i < 8; ++i) {
    const double expected = std::ldexp(static_cast<double>(raw.next() >> 11), -53);
    const double u = stream.uniform();
    EXPECT_EQ(u, expected);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Random, NormalIsBoxMullerOfTwoUniformsFirstDrawnFirst) {
  RandomStream uniforms(3, "k"), normals(3, "k");
  for (int i = 0; i < 8; ++i) {
    const double u1 = uniforms.uniform();
    const double u2 = uniforms.uniform();
    // ln and cos from the loop's own functions (SLEEF's log, sincos.hpp's cos), whose
    // values do not depend on the lane; glibc's agree to rounding.
    const double expected =
        std::sqrt(-2.0 * elementary::log(1.0 - u1)) * cosine(2.0 * M_PI * u2);
    const double got = normals.normal();
    EXPECT_EQ(got, expected);
    EXPECT_NEAR(got, std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * M_PI * u2),
                1e-15 * (1.0 + std::abs(got)));
  }
}

TEST(Random, NormalHasZeroMeanAndUnitVarianceOverManyDraws) {
  // 2e5 draws: the standard error of the mean is 2.2e-3, of the variance 3.2e-3;
  // the bounds are five of those.
  RandomStream stream(1, "moments");
  constexpr int kDraws = 200'000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double n = stream.normal();
    sum += n;
    sum_sq += n * n;
  }
  const double mean = sum / kDraws;
  const double variance = sum_sq / kDraws - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.011);
  EXPECT_NEAR(variance, 1.0, 0.016);
}

TEST(Sensor, BlockDrawsAreEachStreamsNormalsInDrawOrder) {
  // GIVEN noise on four channels (none on theta and y) and more draws than a block
  // THEN each held draw is sigma * normal() of its channel's stream, bit for bit,
  // across block boundaries (the cosines are evaluated sorted by angle), and the
  // channels without noise hold exactly 0.
  SensorConfig config;
  config.noise = {0.1, 0.0, 0.3, 1e-3, 0.0, 2.5};
  constexpr std::uint64_t kSeed = 7;
  SensorModel sensor(config, kSeed);
  std::array<RandomStream, kChannels> streams = {
      RandomStream(kSeed, "sensors.phi"), RandomStream(kSeed, "sensors.theta"),
      RandomStream(kSeed, "sensors.psi"), RandomStream(kSeed, "sensors.x"),
      RandomStream(kSeed, "sensors.y"),   RandomStream(kSeed, "sensors.z")};
  constexpr std::size_t kDraws = 3 * SensorModel::kBlockDraws + 5;
  for (std::size_t k = 0; k < kDraws; ++k) {
    sensor.draw();
    const PerChannel y = sensor.measure(PerChannel{});  // 0 + 0 + sigma n = sigma n
    for (std::size_t i = 0; i < kChannels; ++i) {
      const double expected = config.noise[i] > 0.0 ? config.noise[i] * streams[i].normal() : 0.0;
      ASSERT_EQ(y[i], expected) << "draw " << k << ", channel " << kChannelNames[i];
    }
  }
}

}  // namespace
}  // namespace quadsim
