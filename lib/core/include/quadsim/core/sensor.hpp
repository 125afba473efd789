// The position sensor (SPEC §12.3): y_i = Q(q_i + b_i + sigma_i n_i), with
// Q(y) = q round(y / q) for a quantization step q > 0 (std::round), else y.
// n_i is drawn from the stream `sensors.<channel>` once per step (or per sample of
// a sampled controller) and held over the integrator's stages; the quantization
// applies at every stage. The plant, the disturbance and the metrics never see y.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "quadsim/core/random.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

class SensorModel {
 public:
  /// Draws made at once, per stream, so that their logarithms and cosines are
  /// evaluated two at a time (see draw_block).
  static constexpr std::size_t kBlockDraws = 64;

  SensorModel(const SensorConfig& config, std::uint64_t seed);

  /// Whether any value is non-zero; when not, y = q.
  [[nodiscard]] bool active() const { return active_; }

  /// Draws n_k for the next step or sample (channels in SPEC §1 order).
  void draw();

  /// y of the true positions q with the draw held since the last draw().
  [[nodiscard]] PerChannel measure(const PerChannel& q) const {
    const auto measured = [&](std::size_t i) {
      const double y = q[i] + bias_[i] + held_noise_[i];
      return quantized_ && step_[i] > 0.0 ? step_[i] * std::round(y / step_[i]) : y;
    };
    // Stored two channels at a time, as the loop loads them (simd.hpp).
    PerChannel y;
    for (std::size_t i = 0; i < kChannels; i += 2) {
      simd::store(&y[i], simd::Double2{measured(i), measured(i + 1)});
    }
    return y;
  }

 private:
  /// sigma_i n_i of the next kBlockDraws draws of every stream.
  void draw_block();

  std::array<RandomStream, kChannels> streams_;
  PerChannel sigma_{}, bias_{}, step_{};
  PerChannel held_noise_{};  // sigma_i n_i,k
  std::array<PerChannel, kBlockDraws> block_noise_{};  // 0 on the channels without noise
  std::size_t next_draw_ = kBlockDraws;  // the next draw's index in block_noise_
  std::array<std::size_t, kChannels> noisy_{};  // the channels with sigma_i > 0
  std::size_t noisy_channels_ = 0;
  bool active_ = false;
  bool quantized_ = false;  // any step_i > 0
};

}  // namespace quadsim
