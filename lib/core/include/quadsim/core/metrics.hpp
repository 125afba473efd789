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

/// Accumulates all three tables, one sample at a time. The per-channel sums are
/// kept as arrays over channels so that each add() is a few short loops; the
/// trapezoid rule is applied at the end as dt (sum f_k - (f_0 + f_n) / 2).
/// T is double, or a lane type (simd.hpp) whose lane k accumulates scenario k's
/// samples with the same operations: lane(k) is then scenario k's accumulator.
template <class T>
class MetricsAccumulatorOf {
 public:
  using Channels = PerChannelOf<T>;
  using Controls = InputsOf<T>;

  /// `lumped_is_disturbance`: delta = d at every sample (no mismatch, ideal
  /// actuators, SPEC §13.7), so its FIT and RMSE are d's and need no sums of their own.
  explicit MetricsAccumulatorOf(double dt, bool lumped_is_disturbance = false)
      : dt_(dt), lumped_is_disturbance_(lumped_is_disturbance) {}

  /// Sample k at t = k dt: tracking error e = r - q, disturbance d and its
  /// estimate, the inputs u_k and the lumped disturbance delta.
  void add(double t, const Channels& tracking_error, const Channels& disturbance,
           const Channels& disturbance_estimate, const Controls& control,
           const Channels& lumped_disturbance) {
    add_sample(t, tracking_error, disturbance, disturbance_estimate, control);
    if (!lumped_is_disturbance_) add_lumped(lumped_disturbance, disturbance_estimate);
  }
  /// The same with delta = d (no model mismatch, ideal actuators).
  void add(double t, const Channels& tracking_error, const Channels& disturbance,
           const Channels& disturbance_estimate, const Controls& control) {
    add(t, tracking_error, disturbance, disturbance_estimate, control, disturbance);
  }

  /// Tables over the samples added so far; T is the span they cover.
  [[nodiscard]] MetricTables finish() const
    requires simd::kScalar<T>;

  /// Lane k's accumulator: what a single run of scenario k holds after the same samples.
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
  /// integrands, and finish() computes the integrands again, so that no
  /// sample's integrands leave the registers.
  struct Sample {
    Channels error{}, estimate_error{};  // e, d - d_hat
  };
  /// One channel's integrands at t of e and d - d_hat.
  struct ChannelIntegrands {
    T squared_error, absolute_error, time_weighted_absolute_error, squared_estimate_error;
  };
  /// The same operations at every sample and in finish().
  [[gnu::always_inline]] static ChannelIntegrands channel_integrands(double t, T e,
                                                                     T estimate_error) {
    const T abs_e = simd::abs_of(e);
    return {e * e, abs_e, t * abs_e, estimate_error * estimate_error};
  }
  /// The integrands at t of e, d - d_hat and u (finish()'s first and last sample).
  static Integrands integrands(double t, const Channels& e, const Channels& estimate_error,
                               const Controls& u) {
    Integrands f;
    for (std::size_t i = 0; i < kChannels; ++i) {
      const ChannelIntegrands c = channel_integrands(t, e[i], estimate_error[i]);
      f.squared_error[i] = c.squared_error;
      f.absolute_error[i] = c.absolute_error;
      f.time_weighted_absolute_error[i] = c.time_weighted_absolute_error;
      f.squared_estimate_error[i] = c.squared_estimate_error;
    }
    for (std::size_t j = 0; j < kInputs; ++j) f.squared_control[j] = u[j] * u[j];
    return f;
  }
  /// Everything but delta's sums (which add_lumped keeps, after it). Channel by
  /// channel, each integrand added as soon as it is computed, so that no
  /// channel's values wait in memory for the others'; each sum gets the same
  /// additions in the same order as with the integrands computed first.
  void add_sample(double t, const Channels& e, const Channels& d, const Channels& d_hat,
                  const Controls& u) {
    using simd::abs_of;
    using simd::max_of;
    const bool first_sample = count_ == 0;
    if (first_sample) {
      first_control_ = u;
      previous_control_ = u;  // so that u_0 adds |u_0 - u_0| = 0 to TV
    }
    ++count_;
    const double inverse_count = 1.0 / static_cast<double>(count_);
    for (std::size_t i = 0; i < kChannels; ++i) {
      last_.error[i] = e[i];
      last_.estimate_error[i] = d[i] - d_hat[i];
      const ChannelIntegrands f = channel_integrands(t, e[i], last_.estimate_error[i]);
      sums_.squared_error[i] += f.squared_error;
      sums_.absolute_error[i] += f.absolute_error;
      sums_.time_weighted_absolute_error[i] += f.time_weighted_absolute_error;
      sums_.squared_estimate_error[i] += f.squared_estimate_error;
      max_abs_error_[i] = max_of(max_abs_error_[i], f.absolute_error);
      // Welford's running mean and squared deviation (SPEC §7 forbids sum d^2 - n mean^2).
      const T delta = d[i] - disturbance_mean_[i];
      disturbance_mean_[i] += delta * inverse_count;
      disturbance_m2_[i] += delta * (d[i] - disturbance_mean_[i]);
    }
    if (first_sample) first_ = last_;

    for (std::size_t j = 0; j < kInputs; ++j) {
      sums_.squared_control[j] += u[j] * u[j];
      // TV sums |u_k - u_{k-1}| from k = 1; at k = 0 previous_control_ is u_0 itself.
      total_variation_[j] += abs_of(u[j] - previous_control_[j]);
      max_abs_control_[j] = max_of(max_abs_control_[j], abs_of(u[j]));
      previous_control_[j] = u[j];
    }
    last_time_ = t;
  }

  void add_lumped(const Channels& lumped, const Channels& d_hat) {
    const double inverse_count = 1.0 / static_cast<double>(count_);  // count_ includes this sample
    for (std::size_t i = 0; i < kChannels; ++i) {
      const T lumped_estimate_error = lumped[i] - d_hat[i];
      const T squared = lumped_estimate_error * lumped_estimate_error;
      if (count_ == 1) lumped_error_first_[i] = squared;
      lumped_error_last_[i] = squared;
      lumped_error_sum_[i] += squared;
      const T delta = lumped[i] - lumped_mean_[i];
      lumped_mean_[i] += delta * inverse_count;
      lumped_m2_[i] += delta * (lumped[i] - lumped_mean_[i]);
    }
  }

  double dt_;
  bool lumped_is_disturbance_;
  long long count_ = 0;
  double last_time_ = 0.0;
  Integrands sums_{};
  // The first sample is at t = 0; the last's u is previous_control_, its t last_time_.
  Sample first_{}, last_{};
  Controls first_control_{};
  // (delta - d_hat)^2: its sum, first and last sample (kept apart from Integrands,
  // whose copy a sample costs, as most runs have delta = d).
  Channels lumped_error_sum_{}, lumped_error_first_{}, lumped_error_last_{};
  Channels max_abs_error_{};  // |e(T)| is |last_.error|
  Channels disturbance_mean_{}, disturbance_m2_{};  // Welford, per channel
  Channels lumped_mean_{}, lumped_m2_{};            // the same for delta
  Controls total_variation_{}, max_abs_control_{}, previous_control_{};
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
  return one;
}

/// The actuator table (SPEC §13.2), one sample at a time; T as for
/// MetricsAccumulatorOf, lane(k) scenario k's accumulator.
template <class T>
class ActuatorMetricsAccumulatorOf {
 public:
  using Rotors = std::array<T, 4>;

  explicit ActuatorMetricsAccumulatorOf(double dt) : dt_(dt) {}
  /// `clamped`: which rotors' commands the limits clamped; `speed`: the actual omega.
  void add(const std::array<simd::MaskOf<T>, 4>& clamped, const Rotors& speed) {
    for (std::size_t r = 0; r < 4; ++r) {
      const T indicator =
          simd::select<T>(clamped[r], simd::broadcast<T>(1.0), simd::broadcast<T>(0.0));
      if (count_ == 0) first_clamped_[r] = indicator;
      last_clamped_[r] = indicator;
      clamped_sum_[r] += indicator;
      speed_sum_[r] += speed[r];
      max_speed_[r] = simd::max_of(max_speed_[r], speed[r]);  // std::max's order
    }
    ++count_;
  }
  [[nodiscard]] std::array<ActuatorMetrics, 4> finish() const
    requires simd::kScalar<T>;

  /// Lane k's accumulator: what a single run of scenario k holds after the same samples.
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
    return one;
  }

 private:
  template <class>
  friend class ActuatorMetricsAccumulatorOf;
  double dt_;
  long long count_ = 0;
  Rotors clamped_sum_{}, first_clamped_{}, last_clamped_{};
  Rotors speed_sum_{}, max_speed_{};
};
using ActuatorMetricsAccumulator = ActuatorMetricsAccumulatorOf<double>;
extern template class ActuatorMetricsAccumulatorOf<double>;

}  // namespace quadsim
