#include "quadsim/core/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace quadsim {

void MetricsAccumulator::add_sample(double t, const PerChannel& e, const PerChannel& d,
                                    const PerChannel& d_hat, const Inputs& u) {
  Integrands f;
  for (std::size_t i = 0; i < kChannels; ++i) {
    const double abs_e = std::abs(e[i]);
    const double estimate_error = d[i] - d_hat[i];
    f.squared_error[i] = e[i] * e[i];
    f.absolute_error[i] = abs_e;
    f.time_weighted_absolute_error[i] = t * abs_e;
    f.squared_estimate_error[i] = estimate_error * estimate_error;
  }
  for (std::size_t j = 0; j < kInputs; ++j) f.squared_control[j] = u[j] * u[j];
  if (count_ == 0) first_ = f;
  last_ = f;
  for (std::size_t i = 0; i < kChannels; ++i) {
    sums_.squared_error[i] += f.squared_error[i];
    sums_.absolute_error[i] += f.absolute_error[i];
    sums_.time_weighted_absolute_error[i] += f.time_weighted_absolute_error[i];
    sums_.squared_estimate_error[i] += f.squared_estimate_error[i];
    max_abs_error_[i] = std::max(max_abs_error_[i], f.absolute_error[i]);
    last_abs_error_[i] = f.absolute_error[i];
  }

  // Welford's running mean and squared deviation (SPEC §7 forbids sum d^2 - n mean^2).
  ++count_;
  const double inverse_count = 1.0 / static_cast<double>(count_);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const double delta = d[i] - disturbance_mean_[i];
    disturbance_mean_[i] += delta * inverse_count;
    disturbance_m2_[i] += delta * (d[i] - disturbance_mean_[i]);
  }

  for (std::size_t j = 0; j < kInputs; ++j) {
    sums_.squared_control[j] += f.squared_control[j];
    // TV sums |u_k - u_{k-1}| from k = 1; at k = 0 previous_control_ is u_0 itself.
    const double previous = count_ == 1 ? u[j] : previous_control_[j];
    total_variation_[j] += std::abs(u[j] - previous);
    max_abs_control_[j] = std::max(max_abs_control_[j], std::abs(u[j]));
    previous_control_[j] = u[j];
  }
  last_time_ = t;
}

void MetricsAccumulator::add_lumped(const PerChannel& lumped, const PerChannel& d_hat) {
  const double inverse_count = 1.0 / static_cast<double>(count_);  // count_ includes this sample
  for (std::size_t i = 0; i < kChannels; ++i) {
    const double lumped_estimate_error = lumped[i] - d_hat[i];
    const double squared = lumped_estimate_error * lumped_estimate_error;
    if (count_ == 1) lumped_error_first_[i] = squared;
    lumped_error_last_[i] = squared;
    lumped_error_sum_[i] += squared;
    const double delta = lumped[i] - lumped_mean_[i];
    lumped_mean_[i] += delta * inverse_count;
    lumped_m2_[i] += delta * (lumped[i] - lumped_mean_[i]);
  }
}

MetricTables MetricsAccumulator::finish() const {
  MetricTables tables;
  const double span = last_time_;  // samples start at t = 0
  const auto trapezoid = [&](const auto& sums, const auto& first, const auto& last, std::size_t i) {
    return count_ < 2 ? 0.0 : dt_ * (sums[i] - 0.5 * (first[i] + last[i]));
  };
  for (std::size_t i = 0; i < kChannels; ++i) {
    TrackingMetrics& tr = tables.tracking[i];
    tr.ISE = trapezoid(sums_.squared_error, first_.squared_error, last_.squared_error, i);
    tr.IAE = trapezoid(sums_.absolute_error, first_.absolute_error, last_.absolute_error, i);
    tr.ITAE = trapezoid(sums_.time_weighted_absolute_error, first_.time_weighted_absolute_error,
                        last_.time_weighted_absolute_error, i);
    tr.RMSE = span > 0.0 ? std::sqrt(tr.ISE / span) : 0.0;
    tr.max_abs = max_abs_error_[i];
    tr.final_abs = last_abs_error_[i];

    DisturbanceMetrics& di = tables.disturbance[i];
    // FIT is undefined for a constant disturbance: NaN, printed "n/a" (SPEC §7).
    // ||d - d_hat|| over the samples is the root of the plain sum of squares.
    const auto fit = [](double m2, double squared_error_sum) {
      const double spread = std::sqrt(m2);
      return spread > 0.0 ? 100.0 * (1.0 - std::sqrt(squared_error_sum) / spread)
                          : std::numeric_limits<double>::quiet_NaN();
    };
    const auto rms = [&](const PerChannel& sums, const PerChannel& first, const PerChannel& last) {
      const double integral = trapezoid(sums, first, last, i);
      return span > 0.0 ? std::sqrt(integral / span) : 0.0;
    };
    di.FIT = fit(disturbance_m2_[i], sums_.squared_estimate_error[i]);
    di.RMSE = rms(sums_.squared_estimate_error, first_.squared_estimate_error,
                  last_.squared_estimate_error);
    // The same against delta (SPEC §13.7).
    if (lumped_is_disturbance_) {
      di.FIT_lumped = di.FIT;
      di.RMSE_lumped = di.RMSE;
    } else {
      di.FIT_lumped = fit(lumped_m2_[i], lumped_error_sum_[i]);
      di.RMSE_lumped = rms(lumped_error_sum_, lumped_error_first_, lumped_error_last_);
    }
  }
  for (std::size_t j = 0; j < kInputs; ++j) {
    tables.control[j] = {total_variation_[j],
                         trapezoid(sums_.squared_control, first_.squared_control,
                                   last_.squared_control, j),
                         max_abs_control_[j]};
  }
  return tables;
}

void ActuatorMetricsAccumulator::add(const std::array<bool, 4>& clamped,
                                     const std::array<double, 4>& speed) {
  for (std::size_t r = 0; r < 4; ++r) {
    const double indicator = clamped[r] ? 1.0 : 0.0;
    if (count_ == 0) first_clamped_[r] = indicator;
    last_clamped_[r] = indicator;
    clamped_sum_[r] += indicator;
    speed_sum_[r] += speed[r];
    max_speed_[r] = std::max(max_speed_[r], speed[r]);
  }
  ++count_;
}

std::array<ActuatorMetrics, 4> ActuatorMetricsAccumulator::finish() const {
  std::array<ActuatorMetrics, 4> table{};
  for (std::size_t r = 0; r < 4; ++r) {
    table[r].saturated_time =
        count_ < 2 ? 0.0 : dt_ * (clamped_sum_[r] - 0.5 * (first_clamped_[r] + last_clamped_[r]));
    table[r].max_speed = max_speed_[r];
    table[r].mean_speed = count_ > 0 ? speed_sum_[r] / static_cast<double>(count_) : 0.0;
  }
  return table;
}

}  // namespace quadsim
