#include "quadsim/core/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace quadsim {

MetricsAccumulator::Integrands MetricsAccumulator::integrands(double t, const PerChannel& e,
                                                              const PerChannel& d,
                                                              const PerChannel& d_hat,
                                                              const Inputs& u) {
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
  return f;
}

void MetricsAccumulator::add(double t, const PerChannel& tracking_error,
                             const PerChannel& disturbance,
                             const PerChannel& disturbance_estimate, const Inputs& control) {
  const Integrands f = integrands(t, tracking_error, disturbance, disturbance_estimate, control);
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
    const double delta = disturbance[i] - disturbance_mean_[i];
    disturbance_mean_[i] += delta * inverse_count;
    disturbance_m2_[i] += delta * (disturbance[i] - disturbance_mean_[i]);
  }

  for (std::size_t j = 0; j < kInputs; ++j) {
    sums_.squared_control[j] += f.squared_control[j];
    // TV sums |u_k - u_{k-1}| from k = 1; at k = 0 previous_control_ is u_0 itself.
    const double previous = count_ == 1 ? control[j] : previous_control_[j];
    total_variation_[j] += std::abs(control[j] - previous);
    max_abs_control_[j] = std::max(max_abs_control_[j], std::abs(control[j]));
    previous_control_[j] = control[j];
  }
  last_time_ = t;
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
    const double spread = std::sqrt(disturbance_m2_[i]);
    // FIT is undefined for a constant disturbance: NaN, printed "n/a" (SPEC §7).
    // ||d - d_hat|| over the samples is the root of the plain sum of squares.
    di.FIT = spread > 0.0 ? 100.0 * (1.0 - std::sqrt(sums_.squared_estimate_error[i]) / spread)
                          : std::numeric_limits<double>::quiet_NaN();
    const double estimate_ise = trapezoid(sums_.squared_estimate_error,
                                          first_.squared_estimate_error,
                                          last_.squared_estimate_error, i);
    di.RMSE = span > 0.0 ? std::sqrt(estimate_ise / span) : 0.0;
  }
  for (std::size_t j = 0; j < kInputs; ++j) {
    tables.control[j] = {total_variation_[j],
                         trapezoid(sums_.squared_control, first_.squared_control,
                                   last_.squared_control, j),
                         max_abs_control_[j]};
  }
  return tables;
}

}  // namespace quadsim
