#include "quadsim/core/sensor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>

namespace quadsim {

namespace {

std::array<RandomStream, kChannels> sensor_streams(std::uint64_t seed) {
  const auto stream = [seed](std::size_t i) {
    return RandomStream(seed, fmt::format("sensors.{}", kChannelNames[i]));
  };
  return {stream(0), stream(1), stream(2), stream(3), stream(4), stream(5)};
}

}  // namespace

SensorModel::SensorModel(const SensorConfig& config, std::uint64_t seed)
    : streams_(sensor_streams(seed)),
      sigma_(config.noise),
      bias_(config.bias),
      step_(config.quantization),
      active_(config.active()),
      quantized_(std::any_of(step_.begin(), step_.end(), [](double q) { return q > 0.0; })) {
  // A channel without noise draws nothing and holds 0.
  for (std::size_t i = 0; i < kChannels; ++i) {
    if (sigma_[i] > 0.0) noisy_[noisy_channels_++] = i;
  }
}

void SensorModel::draw() {
  if (!active_) return;
  if (next_draw_ == kBlockDraws) draw_block();
  held_noise_ = block_noise_[next_draw_++];
}

void SensorModel::draw_block() {
  // Box-Muller (SPEC §12.1) in passes. The angles 2 pi u2 are uniform, and glibc's
  // cos takes a different path per range and quadrant of its argument: in draw
  // order its branches are mispredicted (a micro-benchmark: ~20 ns a cosine, ~11.5
  // ns in the order of a counting sort by angle). So first every stream's (radius,
  // angle) in draw order, then the cosines in the order of kAngleBuckets, then
  // sigma (radius cos) as sigma * normal() computes it: bit for bit the same draws.
  constexpr std::size_t kAngleBuckets = 32;
  constexpr double kBucketsPerRadian = kAngleBuckets / (2.0 * std::numbers::pi);
  constexpr std::size_t kDraws = kBlockDraws * kChannels;  // index c kBlockDraws + j
  std::array<double, kDraws> radius, angle, cosine;
  std::array<std::uint8_t, kDraws> bucket;
  std::array<std::uint16_t, kAngleBuckets + 1> bucket_start{};
  const std::size_t drawn = noisy_channels_ * kBlockDraws;
  for (std::size_t c = 0; c < noisy_channels_; ++c) {
    RandomStream& stream = streams_[noisy_[c]];
    for (std::size_t j = 0; j < kBlockDraws; ++j) {
      const std::size_t d = c * kBlockDraws + j;
      const RandomStream::Polar p = stream.polar();
      radius[d] = p.radius;
      angle[d] = p.angle;
      bucket[d] = static_cast<std::uint8_t>(
          std::min(static_cast<std::size_t>(p.angle * kBucketsPerRadian), kAngleBuckets - 1));
      ++bucket_start[bucket[d] + 1];
    }
  }
  for (std::size_t b = 0; b < kAngleBuckets; ++b) bucket_start[b + 1] += bucket_start[b];
  std::array<std::uint16_t, kDraws> by_angle;
  for (std::size_t d = 0; d < drawn; ++d) {
    by_angle[bucket_start[bucket[d]]++] = static_cast<std::uint16_t>(d);
  }
  for (std::size_t k = 0; k < drawn; ++k) cosine[by_angle[k]] = std::cos(angle[by_angle[k]]);
  for (std::size_t c = 0; c < noisy_channels_; ++c) {
    const std::size_t i = noisy_[c];
    for (std::size_t j = 0; j < kBlockDraws; ++j) {
      const std::size_t d = c * kBlockDraws + j;
      block_noise_[j][i] = sigma_[i] * (radius[d] * cosine[d]);
    }
  }
  next_draw_ = 0;
}

}  // namespace quadsim
