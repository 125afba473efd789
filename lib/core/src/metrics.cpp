#include "quadsim/core/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace quadsim {

template <class T>
MetricTables MetricsAccumulatorOf<T>::finish() const
  requires simd::kScalar<T>
{
  MetricTables tables;
  const double span = last_time_;  // samples start at t = 0
  const Integrands first = integrands(0.0, first_.error, first_.estimate_error, first_control_);
  const Integrands last =
      integrands(last_time_, last_.error, last_.estimate_error, previous_control_);
  const auto trapezoid = [&](const auto& sums, const auto& from, const auto& to, std::size_t i) {
    return count_ < 2 ? 0.0 : dt_ * (sums[i] - 0.5 * (from[i] + to[i]));
  };
  for (std::size_t i = 0; i < kChannels; ++i) {
    TrackingMetrics& tr = tables.tracking[i];
    tr.ISE = trapezoid(sums_.squared_error, first.squared_error, last.squared_error, i);
    tr.IAE = trapezoid(sums_.absolute_error, first.absolute_error, last.absolute_error, i);
    tr.ITAE = trapezoid(sums_.time_weighted_absolute_error, first.time_weighted_absolute_error,
                        last.time_weighted_absolute_error, i);
    tr.RMSE = span > 0.0 ? std::sqrt(tr.ISE / span) : 0.0;
    tr.max_abs = max_abs_error_[i];
    tr.final_abs = last.absolute_error[i];

    DisturbanceMetrics& di = tables.disturbance[i];
    // FIT is undefined for a constant disturbance: NaN, printed "n/a" (SPEC §7).
    // ||d - d_hat|| over the samples is the root of the plain sum of squares.
    const auto fit = [](double m2, double squared_error_sum) {
      const double spread = std::sqrt(m2);
      return spread > 0.0 ? 100.0 * (1.0 - std::sqrt(squared_error_sum) / spread)
                          : std::numeric_limits<double>::quiet_NaN();
    };
    const auto rms = [&](const PerChannel& sums, const PerChannel& from, const PerChannel& to) {
      const double integral = trapezoid(sums, from, to, i);
      return span > 0.0 ? std::sqrt(integral / span) : 0.0;
    };
    di.FIT = fit(disturbance_m2_[i], sums_.squared_estimate_error[i]);
    di.RMSE = rms(sums_.squared_estimate_error, first.squared_estimate_error,
                  last.squared_estimate_error);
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
                         trapezoid(sums_.squared_control, first.squared_control,
                                   last.squared_control, j),
                         max_abs_control_[j]};
  }
  return tables;
}

template class MetricsAccumulatorOf<double>;

template <class T>
std::array<ActuatorMetrics, 4> ActuatorMetricsAccumulatorOf<T>::finish() const
  requires simd::kScalar<T>
{
  std::array<ActuatorMetrics, 4> table{};
  for (std::size_t r = 0; r < 4; ++r) {
    table[r].saturated_time =
        count_ < 2 ? 0.0 : dt_ * (clamped_sum_[r] - 0.5 * (first_clamped_[r] + last_clamped_[r]));
    table[r].max_speed = max_speed_[r];
    table[r].mean_speed = count_ > 0 ? speed_sum_[r] / static_cast<double>(count_) : 0.0;
  }
  return table;
}

template class ActuatorMetricsAccumulatorOf<double>;

}  // namespace quadsim
