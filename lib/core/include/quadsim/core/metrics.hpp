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
};

/// Streaming trapezoid integral of f(t) sampled at t_k = k dt.
class TrapezoidIntegral {
 public:
  void add(double f) {
    if (count_ == 0) first_ = f;
    sum_ += f;
    last_ = f;
    ++count_;
  }
  /// dt (sum f_k - (f_0 + f_n)/2); zero for fewer than two samples.
  [[nodiscard]] double value(double dt) const {
    if (count_ < 2) return 0.0;
    return dt * (sum_ - 0.5 * (first_ + last_));
  }

 private:
  double sum_ = 0.0;
  double first_ = 0.0;
  double last_ = 0.0;
  long long count_ = 0;
};

/// Welford's running mean and sum of squared deviations (SPEC §7 forbids
/// sum d^2 - n mean^2).
class RunningVariance {
 public:
  void add(double x) {
    ++count_;
    const double delta = x - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (x - mean_);
  }
  [[nodiscard]] double sum_squared_deviation() const { return m2_; }
  [[nodiscard]] double mean() const { return mean_; }
  [[nodiscard]] long long count() const { return count_; }

 private:
  long long count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

/// Accumulates all three tables, one sample at a time.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double dt) : dt_(dt) {}

  /// Sample k at t = k dt: tracking error e = r - q, disturbance d and its
  /// estimate, and the inputs u_k.
  void add(double t, const PerChannel& tracking_error, const PerChannel& disturbance,
           const PerChannel& disturbance_estimate, const Inputs& control);

  /// Tables over the samples added so far; T is the span they cover.
  [[nodiscard]] MetricTables finish() const;

 private:
  struct ChannelAccumulator {
    TrapezoidIntegral squared, absolute, time_weighted_absolute;
    double max_abs = 0.0, last_abs = 0.0;
    TrapezoidIntegral squared_estimate_error;
    double sum_squared_estimate_error = 0.0;
    RunningVariance disturbance;
  };
  struct InputAccumulator {
    TrapezoidIntegral squared;
    double total_variation = 0.0, max_abs = 0.0, previous = 0.0;
  };

  double dt_;
  long long count_ = 0;
  double last_time_ = 0.0;
  std::array<ChannelAccumulator, kChannels> channels_{};
  std::array<InputAccumulator, kInputs> inputs_{};
};

}  // namespace quadsim
