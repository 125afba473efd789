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
#include <type_traits>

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

  [[nodiscard]] bool quantized() const { return quantized_; }
  [[nodiscard]] const PerChannel& bias() const { return bias_; }
  [[nodiscard]] const PerChannel& quantization() const { return step_; }
  /// sigma_i n_i of the draw held since the last draw().
  [[nodiscard]] const PerChannel& held_noise() const { return held_noise_; }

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

/// The sensors of a batch's lanes, lane k scenario k's: each lane's SensorModel
/// draws from its own streams; measure() computes y as SensorModel::measure does,
/// lane by lane. The lanes share whether they are quantized (batch_key).
template <class T>
class SensorLanes {
 public:
  static constexpr std::size_t kLanes = simd::kLaneCount<T>;

  /// `lanes[k]` for k < count, the last one again for the lanes beyond.
  SensorLanes(const SensorModel* const* lanes, std::size_t count) {
    for (std::size_t k = 0; k < kLanes; ++k) lanes_[k] = lanes[k < count ? k : count - 1];
    active_ = lanes_[0]->active();
    quantized_ = lanes_[0]->quantized();
    for (std::size_t i = 0; i < kChannels; ++i) {
      bias_[i] = simd::gather<T>([&](std::size_t k) { return lanes_[k]->bias()[i]; });
      step_[i] = simd::gather<T>([&](std::size_t k) { return lanes_[k]->quantization()[i]; });
    }
    held();
  }

  [[nodiscard]] bool active() const { return active_; }

  /// Takes every lane's draw (after each SensorModel's draw()).
  void held() {
    for (std::size_t i = 0; i < kChannels; ++i) {
      noise_[i] = simd::gather<T>([&](std::size_t k) { return lanes_[k]->held_noise()[i]; });
    }
  }

  [[nodiscard]] PerChannelOf<T> measure(const PerChannelOf<T>& q) const {
    PerChannelOf<T> y;
    for (std::size_t i = 0; i < kChannels; ++i) {
      y[i] = q[i] + bias_[i] + noise_[i];
      if (quantized_) {
        for (std::size_t k = 0; k < kLanes; ++k) {
          const double step = step_[i][k];
          if (step > 0.0) y[i][k] = step * std::round(y[i][k] / step);
        }
      }
    }
    return y;
  }

 private:
  std::array<const SensorModel*, kLanes> lanes_{};
  PerChannelOf<T> bias_{}, step_{}, noise_{};
  bool active_ = false;
  bool quantized_ = false;
};

/// A single run's sensor, or a batch's.
template <class T>
using SensorOf = std::conditional_t<simd::kScalar<T>, SensorModel, SensorLanes<T>>;

}  // namespace quadsim
