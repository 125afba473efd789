// Metrics at full rate over k = 0..N (SPEC §7). Integrals use the trapezoidal rule
// over the N+1 samples; the accumulators are streaming so memory does not grow
// with duration.
#pragma once

#include <array>
#include <cstddef>
#include <limits>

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
class MetricsAccumulator {
 public:
  /// `lumped_is_disturbance`: delta = d at every sample (no mismatch, ideal
  /// actuators, SPEC §13.7), so its FIT and RMSE are d's and need no sums of their own.
  explicit MetricsAccumulator(double dt, bool lumped_is_disturbance = false)
      : dt_(dt), lumped_is_disturbance_(lumped_is_disturbance) {}

  /// Sample k at t = k dt: tracking error e = r - q, disturbance d and its
  /// estimate, the inputs u_k and the lumped disturbance delta.
  void add(double t, const PerChannel& tracking_error, const PerChannel& disturbance,
           const PerChannel& disturbance_estimate, const Inputs& control,
           const PerChannel& lumped_disturbance) {
    add_sample(t, tracking_error, disturbance, disturbance_estimate, control);
    if (!lumped_is_disturbance_) add_lumped(lumped_disturbance, disturbance_estimate);
  }
  /// The same with delta = d (no model mismatch, ideal actuators).
  void add(double t, const PerChannel& tracking_error, const PerChannel& disturbance,
           const PerChannel& disturbance_estimate, const Inputs& control) {
    add(t, tracking_error, disturbance, disturbance_estimate, control, disturbance);
  }

  /// Tables over the samples added so far; T is the span they cover.
  [[nodiscard]] MetricTables finish() const;

 private:
  /// The integrands of every trapezoid integral but delta's, per channel or input.
  struct Integrands {
    PerChannel squared_error{}, absolute_error{}, time_weighted_absolute_error{};
    PerChannel squared_estimate_error{};
    Inputs squared_control{};
  };
  /// Everything but delta's sums (which add_lumped keeps, after it).
  void add_sample(double t, const PerChannel& e, const PerChannel& d, const PerChannel& d_hat,
                  const Inputs& u);
  void add_lumped(const PerChannel& lumped, const PerChannel& d_hat);

  double dt_;
  bool lumped_is_disturbance_;
  long long count_ = 0;
  double last_time_ = 0.0;
  Integrands sums_{}, first_{}, last_{};
  // (delta - d_hat)^2: its sum, first and last sample (kept apart from Integrands,
  // whose copy a sample costs, as most runs have delta = d).
  PerChannel lumped_error_sum_{}, lumped_error_first_{}, lumped_error_last_{};
  PerChannel max_abs_error_{}, last_abs_error_{};
  PerChannel disturbance_mean_{}, disturbance_m2_{};  // Welford, per channel
  PerChannel lumped_mean_{}, lumped_m2_{};            // the same for delta
  Inputs total_variation_{}, max_abs_control_{}, previous_control_{};
};

/// The actuator table (SPEC §13.2), one sample at a time.
class ActuatorMetricsAccumulator {
 public:
  explicit ActuatorMetricsAccumulator(double dt) : dt_(dt) {}
  void add(const std::array<bool, 4>& clamped, const std::array<double, 4>& speed);
  [[nodiscard]] std::array<ActuatorMetrics, 4> finish() const;

 private:
  double dt_;
  long long count_ = 0;
  std::array<double, 4> clamped_sum_{}, first_clamped_{}, last_clamped_{};
  std::array<double, 4> speed_sum_{}, max_speed_{};
};

}  // namespace quadsim
