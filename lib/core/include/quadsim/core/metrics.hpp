// Metrics at full rate over k = 0..N (SPEC §7). Integrals use the trapezoidal rule
// over the N+1 samples; the accumulators are streaming so memory does not grow
// with duration.
#pragma once

#include <array>
#include <cstddef>
#include <limits>

#include "quadsim/core/simd.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

struct TrackingMetrics {
  double ISE = 0.0;        // int e^2 dt
  double IAE = 0.0;        // int |e| dt
  double ITAE = 0.0;       // int t |e| dt
  double RMSE = 0.0;       // sqrt(ISE / T)
  double max_abs = 0.0;    // max |e|
  double final_abs = 0.0;  // |e(T)|
};

struct DisturbanceMetrics {
  /// 100 (1 - ||d - d_hat|| / ||d - mean d||) [%]; NaN when d is constant.
  double FIT = std::numeric_limits<double>::quiet_NaN();
  double RMSE = 0.0;  // sqrt(int (d - d_hat)^2 dt / T), same convention as tracking
  /// FIT and RMSE against the lumped disturbance delta in place of d (SPEC §13.7).
  double FIT_lumped = std::numeric_limits<double>::quiet_NaN();
  double RMSE_lumped = 0.0;
};

/// One rotor (SPEC §13.2).
struct ActuatorMetrics {
  double saturated_time = 0.0;  // [s] trapezoid of "omega_c was clamped at sample k"
  double max_speed = 0.0;       // [rad/s] of the actual omega
  double mean_speed = 0.0;      // [rad/s] arithmetic over the N+1 samples
};

struct ControlMetrics {
  double total_variation = 0.0;  // sum_k |u_k - u_{k-1}|
  double energy = 0.0;           // int u^2 dt
  double max_abs = 0.0;
};

struct MetricTables {
  std::array<TrackingMetrics, kChannels> tracking{};
  std::array<DisturbanceMetrics, kChannels> disturbance{};
  std::array<ControlMetrics, kInputs> control{};
  bool has_actuators = false;  // rotors: /metrics/actuators
  std::array<ActuatorMetrics, 4> actuators{};
};

/// Accumulates all three tables. The per-channel sums are kept as arrays over
/// channels; the trapezoid rule is applied at the end as dt (sum f_k - (f_0 +
/// f_n) / 2). T is double, or a lane type (simd.hpp) whose lane k accumulates
/// scenario k's samples with the same operations: lane(k) is then scenario k's
/// accumulator.
///
/// A lane type's accumulator keeps a block of kBlock samples (e, d - d_hat, d,
/// u, t and delta's) and folds it into the sums one group of sums at a time,
/// that group held in registers over the block, so that each of its ~80 sums is
/// loaded and stored once a block rather than once a sample (docs/performance.md,
/// "The metrics a block at a time"). A single run folds each sample as it comes:
/// the same fold over a block of one. Each sum gets the same operations in the
/// same order whatever the block, so the results do not depend on where blocks
/// begin or end.
template <class T>
class MetricsAccumulatorOf {
 public:
  using Channels = PerChannelOf<T>;
  using Controls = InputsOf<T>;
  /// Samples a lane type's accumulator keeps before it folds them.
  static constexpr std::size_t kBlock = simd::kScalar<T> ? 1 : 8;

  /// `lumped_is_disturbance`: delta = d at every sample (no mismatch, ideal
  /// actuators, SPEC §13.7), so its FIT and RMSE are d's and need no sums of their own.
  explicit MetricsAccumulatorOf(double dt, bool lumped_is_disturbance = false)
      : dt_(dt), lumped_is_disturbance_(lumped_is_disturbance) {}

  /// Sample k at t = k dt: tracking error e = r - q, disturbance d and its
  /// estimate, the inputs u_k and the lumped disturbance delta.
  [[gnu::always_inline]] void add(double t, const Channels& tracking_error,
                                  const Channels& disturbance,
                                  const Channels& disturbance_estimate, const Controls& control,
                                  const Channels& lumped_disturbance) {
    if constexpr (kBlock == 1) {
      BlockOf<1> one;
      put(one, 0, t, tracking_error, disturbance, disturbance_estimate, control,
          lumped_disturbance);
      fold(one, 1);
    } else {
      // The copy where the caller has the sample in registers; the fold, once a
      // block, out of line.
      put(block_, buffered_, t, tracking_error, disturbance, disturbance_estimate, control,
          lumped_disturbance);
      if (++buffered_ == kBlock) fold_block();
    }
  }
  /// The same with delta = d (no model mismatch, ideal actuators).
  void add(double t, const Channels& tracking_error, const Channels& disturbance,
           const Channels& disturbance_estimate, const Controls& control) {
    add(t, tracking_error, disturbance, disturbance_estimate, control, disturbance);
  }

  /// Tables over the samples added so far; T is the span they cover.
  [[nodiscard]] MetricTables finish() const
    requires simd::kScalar<T>;

  /// Lane k's accumulator: what a single run of scenario k holds after the same
  /// samples (the block's too: lane k of each is folded into it).
  [[nodiscard]] MetricsAccumulatorOf<double> lane(std::size_t k) const;

 private:
  template <class>
  friend class MetricsAccumulatorOf;

  /// The integrands of every trapezoid integral but delta's, per channel or input.
  struct Integrands {
    Channels squared_error{}, absolute_error{}, time_weighted_absolute_error{};
    Channels squared_estimate_error{};
    Controls squared_control{};
  };
  /// What a sample's integrands are computed from but its t and u: the first
  /// and the last sample keep these (12 values) rather than their 28
  /// integrands, and finish() computes the integrands again.
  struct Sample {
    Channels error{}, estimate_error{};  // e, d - d_hat
  };
  /// n <= N samples as add() takes them, with d - d_hat and delta - d_hat
  /// computed; delta's only where it is not d.
  template <std::size_t N>
  struct BlockOf {
    std::array<double, N> time;
    std::array<Channels, N> error, estimate_error, disturbance;
    std::array<Controls, N> control;
    std::array<Channels, N> lumped, lumped_estimate_error;
  };
  /// One channel's tracking integrands at t of e.
  struct TrackingIntegrands {
    T squared_error, absolute_error, time_weighted_absolute_error;
  };
  /// The same operations in the fold and in finish().
  [[gnu::always_inline]] static TrackingIntegrands tracking_integrands(double t, T e) {
    const T abs_e = simd::abs_of(e);
    return {e * e, abs_e, t * abs_e};
  }
  /// The integrands at t of e, d - d_hat and u (finish()'s first and last sample).
  static Integrands integrands(double t, const Channels& e, const Channels& estimate_error,
                               const Controls& u) {
    Integrands f;
    for (std::size_t i = 0; i < kChannels; ++i) {
      const TrackingIntegrands c = tracking_integrands(t, e[i]);
      f.squared_error[i] = c.squared_error;
      f.absolute_error[i] = c.absolute_error;
      f.time_weighted_absolute_error[i] = c.time_weighted_absolute_error;
      f.squared_estimate_error[i] = estimate_error[i] * estimate_error[i];
    }
    for (std::size_t j = 0; j < kInputs; ++j) f.squared_control[j] = u[j] * u[j];
    return f;
  }

  /// A lane type's full block (a single run has none: an explicit instantiation
  /// for double compiles this body all the same under clang, whatever a
  /// requires-clause says).
  [[gnu::noinline]] void fold_block() {
    if constexpr (kBlock > 1) {
      fold(block_, kBlock);
      buffered_ = 0;
    }
  }

  template <std::size_t N>
  [[gnu::always_inline]] void put(BlockOf<N>& block, std::size_t s, double t, const Channels& e,
                                  const Channels& d, const Channels& d_hat, const Controls& u,
                                  const Channels& lumped) const {
    // Each value read before any is stored: the block may alias the arguments
    // for all the compiler knows.
    block.time[s] = t;
    for (std::size_t i = 0; i < kChannels; ++i) {
      const T e_i = e[i], d_i = d[i], d_hat_i = d_hat[i];
      block.error[s][i] = e_i;
      block.estimate_error[s][i] = d_i - d_hat_i;
      block.disturbance[s][i] = d_i;
    }
    for (std::size_t j = 0; j < kInputs; ++j) block.control[s][j] = u[j];
    if (lumped_is_disturbance_) return;
    for (std::size_t i = 0; i < kChannels; ++i) {
      const T lumped_i = lumped[i], d_hat_i = d_hat[i];
      block.lumped[s][i] = lumped_i;
      block.lumped_estimate_error[s][i] = lumped_i - d_hat_i;
    }
  }

  /// Folds block[0..n) (n >= 1), the samples after the count_ so far, into the
  /// sums: a pass over the block for each group of sums, which are copied to
  /// locals (registers) for it. Each sum gets the samples' terms in their order.
  template <std::size_t N>
  [[gnu::always_inline]] void fold(const BlockOf<N>& block, std::size_t n) {
    using simd::abs_of;
    using simd::max_of;
    if (count_ == 0) {
      first_.error = block.error[0];
      first_.estimate_error = block.estimate_error[0];
      first_control_ = block.control[0];
      previous_control_ = block.control[0];  // so that u_0 adds |u_0 - u_0| = 0 to TV
    }
    std::array<double, N> inverse_count;  // 1 / k for sample k = count_ + s + 1 of the run
    for (std::size_t s = 0; s < n; ++s) {
      inverse_count[s] = 1.0 / static_cast<double>(count_ + static_cast<long long>(s) + 1);
    }

    // e: its three integrals and max |e|, channel by channel.
    for (std::size_t i = 0; i < kChannels; ++i) {
      T squared = sums_.squared_error[i], absolute = sums_.absolute_error[i];
      T time_weighted = sums_.time_weighted_absolute_error[i], max_abs = max_abs_error_[i];
      for (std::size_t s = 0; s < n; ++s) {
        const TrackingIntegrands f = tracking_integrands(block.time[s], block.error[s][i]);
        squared += f.squared_error;
        absolute += f.absolute_error;
        time_weighted += f.time_weighted_absolute_error;
        max_abs = max_of(max_abs, f.absolute_error);
      }
      sums_.squared_error[i] = squared;
      sums_.absolute_error[i] = absolute;
      sums_.time_weighted_absolute_error[i] = time_weighted;
      max_abs_error_[i] = max_abs;
    }

    // d - d_hat's integral and Welford's running mean and squared deviation of d.
    fold_estimate(block.estimate_error, block.disturbance, n, inverse_count,
                  sums_.squared_estimate_error, disturbance_mean_, disturbance_m2_);

    // u: its integral, TV (from k = 1: at k = 0 previous_control_ is u_0 itself) and max |u|.
    {
      Controls squared = sums_.squared_control, variation = total_variation_;
      Controls max_abs = max_abs_control_, previous = previous_control_;
      for (std::size_t s = 0; s < n; ++s) {
#pragma GCC unroll 4
        for (std::size_t j = 0; j < kInputs; ++j) {
          const T u = block.control[s][j];
          squared[j] += u * u;
          variation[j] += abs_of(u - previous[j]);
          max_abs[j] = max_of(max_abs[j], abs_of(u));
          previous[j] = u;
        }
      }
      sums_.squared_control = squared;
      total_variation_ = variation;
      max_abs_control_ = max_abs;
      previous_control_ = previous;
    }

    if (!lumped_is_disturbance_) fold_lumped(block, n, inverse_count);
    count_ += static_cast<long long>(n);
    last_.error = block.error[n - 1];
    last_.estimate_error = block.estimate_error[n - 1];
    last_time_ = block.time[n - 1];
  }

  /// Over block[0..n): the sum of error^2 and Welford's running mean and
  /// squared deviation of `value` (SPEC §7 forbids sum v^2 - n mean^2), in
  /// locals (registers), every channel in one pass, as each sample's update
  /// waits on the one before. d's (with d - d_hat) and delta's (with delta - d_hat).
  template <std::size_t N>
  [[gnu::always_inline]] static void fold_estimate(const std::array<Channels, N>& error,
                                                   const std::array<Channels, N>& value,
                                                   std::size_t n,
                                                   const std::array<double, N>& inverse_count,
                                                   Channels& squared_sum, Channels& mean_of,
                                                   Channels& m2_of) {
    Channels squared = squared_sum, mean = mean_of, m2 = m2_of;
    for (std::size_t s = 0; s < n; ++s) {
#pragma GCC unroll 6
      for (std::size_t i = 0; i < kChannels; ++i) {
        squared[i] += error[s][i] * error[s][i];
        const T v = value[s][i];
        const T delta = v - mean[i];
        mean[i] += delta * inverse_count[s];
        m2[i] += delta * (v - mean[i]);
      }
    }
    squared_sum = squared;
    mean_of = mean;
    m2_of = m2;
  }

  /// delta's sums as d's: (delta - d_hat)^2 and Welford's.
  template <std::size_t N>
  [[gnu::always_inline]] void fold_lumped(const BlockOf<N>& block, std::size_t n,
                                          const std::array<double, N>& inverse_count) {
    const auto squared_at = [&](std::size_t s, std::size_t i) {
      return block.lumped_estimate_error[s][i] * block.lumped_estimate_error[s][i];
    };
    fold_estimate(block.lumped_estimate_error, block.lumped, n, inverse_count,
                  lumped_error_sum_, lumped_mean_, lumped_m2_);
    for (std::size_t i = 0; i < kChannels; ++i) {
      if (count_ == 0) lumped_error_first_[i] = squared_at(0, i);
      lumped_error_last_[i] = squared_at(n - 1, i);
    }
  }

  double dt_;
  bool lumped_is_disturbance_;
  long long count_ = 0;  // samples folded
  double last_time_ = 0.0;
  Integrands sums_{};
  // The first sample is at t = 0; the last's u is previous_control_, its t last_time_.
  Sample first_{}, last_{};
  Controls first_control_{};
  // (delta - d_hat)^2: its sum, first and last sample (kept apart from Integrands,
  // as most runs have delta = d).
  Channels lumped_error_sum_{}, lumped_error_first_{}, lumped_error_last_{};
  Channels max_abs_error_{};  // |e(T)| is |last_.error|
  Channels disturbance_mean_{}, disturbance_m2_{};  // Welford, per channel
  Channels lumped_mean_{}, lumped_m2_{};            // the same for delta
  Controls total_variation_{}, max_abs_control_{}, previous_control_{};
  // A lane type's samples not yet folded: block_[0..buffered_).
  struct Empty {};
  [[no_unique_address]] std::conditional_t<kBlock == 1, Empty, BlockOf<kBlock>> block_;
  std::size_t buffered_ = 0;
};
using MetricsAccumulator = MetricsAccumulatorOf<double>;
extern template class MetricsAccumulatorOf<double>;

template <class T>
MetricsAccumulatorOf<double> MetricsAccumulatorOf<T>::lane(std::size_t k) const {
  MetricsAccumulatorOf<double> one(dt_, lumped_is_disturbance_);
  one.count_ = count_;
  one.last_time_ = last_time_;
  const auto copy = [k](auto& to, const auto& from) {
    for (std::size_t i = 0; i < to.size(); ++i) to[i] = simd::lane(from[i], k);
  };
  const auto copy_integrands = [&](auto& to, const Integrands& from) {
    copy(to.squared_error, from.squared_error);
    copy(to.absolute_error, from.absolute_error);
    copy(to.time_weighted_absolute_error, from.time_weighted_absolute_error);
    copy(to.squared_estimate_error, from.squared_estimate_error);
    copy(to.squared_control, from.squared_control);
  };
  copy_integrands(one.sums_, sums_);
  const auto copy_sample = [&](auto& to, const Sample& from) {
    copy(to.error, from.error);
    copy(to.estimate_error, from.estimate_error);
  };
  copy_sample(one.first_, first_);
  copy_sample(one.last_, last_);
  copy(one.first_control_, first_control_);
  copy(one.lumped_error_sum_, lumped_error_sum_);
  copy(one.lumped_error_first_, lumped_error_first_);
  copy(one.lumped_error_last_, lumped_error_last_);
  copy(one.max_abs_error_, max_abs_error_);
  copy(one.disturbance_mean_, disturbance_mean_);
  copy(one.disturbance_m2_, disturbance_m2_);
  copy(one.lumped_mean_, lumped_mean_);
  copy(one.lumped_m2_, lumped_m2_);
  copy(one.total_variation_, total_variation_);
  copy(one.max_abs_control_, max_abs_control_);
  copy(one.previous_control_, previous_control_);
  if constexpr (kBlock > 1) {
    for (std::size_t s = 0; s < buffered_; ++s) {
      MetricsAccumulatorOf<double>::BlockOf<1> sample;
      sample.time[0] = block_.time[s];
      copy(sample.error[0], block_.error[s]);
      copy(sample.estimate_error[0], block_.estimate_error[s]);
      copy(sample.disturbance[0], block_.disturbance[s]);
      copy(sample.control[0], block_.control[s]);
      if (!lumped_is_disturbance_) {
        copy(sample.lumped[0], block_.lumped[s]);
        copy(sample.lumped_estimate_error[0], block_.lumped_estimate_error[s]);
      }
      one.fold(sample, 1);
    }
  }
  return one;
}

/// The actuator table (SPEC §13.2); T as for MetricsAccumulatorOf, lane(k)
/// scenario k's accumulator, and a lane type's samples folded a block at a time
/// in the same way.
template <class T>
class ActuatorMetricsAccumulatorOf {
 public:
  using Rotors = std::array<T, 4>;
  using Clamped = std::array<simd::MaskOf<T>, 4>;
  static constexpr std::size_t kBlock = MetricsAccumulatorOf<T>::kBlock;

  explicit ActuatorMetricsAccumulatorOf(double dt) : dt_(dt) {}
  /// `clamped`: which rotors' commands the limits clamped; `speed`: the actual omega.
  [[gnu::always_inline]] void add(const Clamped& clamped, const Rotors& speed) {
    if constexpr (kBlock == 1) {
      const BlockOf<1> one{{clamped}, {speed}};
      fold(one, 1);
    } else {
      for (std::size_t r = 0; r < 4; ++r) {
        block_.clamped[buffered_][r] = clamped[r];
        block_.speed[buffered_][r] = speed[r];
      }
      if (++buffered_ == kBlock) fold_block();
    }
  }
  [[nodiscard]] std::array<ActuatorMetrics, 4> finish() const
    requires simd::kScalar<T>;

  /// Lane k's accumulator: what a single run of scenario k holds after the same
  /// samples (the block's too).
  [[nodiscard]] ActuatorMetricsAccumulatorOf<double> lane(std::size_t k) const {
    ActuatorMetricsAccumulatorOf<double> one(dt_);
    one.count_ = count_;
    for (std::size_t r = 0; r < 4; ++r) {
      one.clamped_sum_[r] = simd::lane(clamped_sum_[r], k);
      one.first_clamped_[r] = simd::lane(first_clamped_[r], k);
      one.last_clamped_[r] = simd::lane(last_clamped_[r], k);
      one.speed_sum_[r] = simd::lane(speed_sum_[r], k);
      one.max_speed_[r] = simd::lane(max_speed_[r], k);
    }
    if constexpr (kBlock > 1) {
      for (std::size_t s = 0; s < buffered_; ++s) {
        ActuatorMetricsAccumulatorOf<double>::BlockOf<1> sample;
        for (std::size_t r = 0; r < 4; ++r) {
          sample.clamped[0][r] = simd::is_set(block_.clamped[s][r], k);
          sample.speed[0][r] = simd::lane(block_.speed[s][r], k);
        }
        one.fold(sample, 1);
      }
    }
    return one;
  }

 private:
  template <class>
  friend class ActuatorMetricsAccumulatorOf;
  template <std::size_t N>
  struct BlockOf {
    std::array<Clamped, N> clamped;
    std::array<Rotors, N> speed;
  };
  /// As MetricsAccumulatorOf::fold_block.
  [[gnu::noinline]] void fold_block() {
    if constexpr (kBlock > 1) {
      fold(block_, kBlock);
      buffered_ = 0;
    }
  }
  /// Folds block[0..n) (n >= 1) into the sums, rotor by rotor.
  template <std::size_t N>
  [[gnu::always_inline]] void fold(const BlockOf<N>& block, std::size_t n) {
    const auto indicator = [&](std::size_t s, std::size_t r) {
      return simd::select<T>(block.clamped[s][r], simd::broadcast<T>(1.0),
                             simd::broadcast<T>(0.0));
    };
    for (std::size_t r = 0; r < 4; ++r) {
      if (count_ == 0) first_clamped_[r] = indicator(0, r);
      T clamped_sum = clamped_sum_[r], speed_sum = speed_sum_[r], max_speed = max_speed_[r];
      for (std::size_t s = 0; s < n; ++s) {
        clamped_sum += indicator(s, r);
        speed_sum += block.speed[s][r];
        max_speed = simd::max_of(max_speed, block.speed[s][r]);  // std::max's order
      }
      clamped_sum_[r] = clamped_sum;
      speed_sum_[r] = speed_sum;
      max_speed_[r] = max_speed;
      last_clamped_[r] = indicator(n - 1, r);
    }
    count_ += static_cast<long long>(n);
  }

  double dt_;
  long long count_ = 0;  // samples folded
  Rotors clamped_sum_{}, first_clamped_{}, last_clamped_{};
  Rotors speed_sum_{}, max_speed_{};
  struct Empty {};
  [[no_unique_address]] std::conditional_t<kBlock == 1, Empty, BlockOf<kBlock>> block_;
  std::size_t buffered_ = 0;
};
using ActuatorMetricsAccumulator = ActuatorMetricsAccumulatorOf<double>;
extern template class ActuatorMetricsAccumulatorOf<double>;

}  // namespace quadsim
