#include "quadsim/core/sensor.hpp"

#include <fmt/format.h>

#include <algorithm>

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
  // Box-Muller (SPEC §12.1), each stream's draws in its order, two at a time:
  // sigma (radius cos) as sigma * normal() computes it, bit for bit.
  static_assert(kBlockDraws % 2 == 0);
  for (std::size_t c = 0; c < noisy_channels_; ++c) {
    const std::size_t i = noisy_[c];
    for (std::size_t j = 0; j < kBlockDraws; j += 2) {
      const simd::Double2 normal = streams_[i].normals();
      block_noise_[j][i] = sigma_[i] * normal[0];
      block_noise_[j + 1][i] = sigma_[i] * normal[1];
    }
  }
  next_draw_ = 0;
}

}  // namespace quadsim
