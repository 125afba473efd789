#include "quadsim/core/metrics.hpp"

#include <cmath>

namespace quadsim {

void MetricsAccumulator::add(double t, const PerChannel& tracking_error,
                             const PerChannel& disturbance,
                             const PerChannel& disturbance_estimate, const Inputs& control) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    ChannelAccumulator& ch = channels_[i];
    const double e = tracking_error[i];
    const double abs_e = std::abs(e);
    ch.squared.add(e * e);
    ch.absolute.add(abs_e);
    ch.time_weighted_absolute.add(t * abs_e);
    if (abs_e > ch.max_abs) ch.max_abs = abs_e;
    ch.last_abs = abs_e;

    const double estimate_error = disturbance[i] - disturbance_estimate[i];
    ch.squared_estimate_error.add(estimate_error * estimate_error);
    ch.sum_squared_estimate_error += estimate_error * estimate_error;
    ch.disturbance.add(disturbance[i]);
  }
  for (std::size_t j = 0; j < kInputs; ++j) {
    InputAccumulator& in = inputs_[j];
    const double u = control[j];
    in.squared.add(u * u);
    if (count_ > 0) in.total_variation += std::abs(u - in.previous);
    if (std::abs(u) > in.max_abs) in.max_abs = std::abs(u);
    in.previous = u;
  }
  last_time_ = t;
  ++count_;
}

MetricTables MetricsAccumulator::finish() const {
  MetricTables tables;
  const double span = last_time_;  // samples start at t = 0
  for (std::size_t i = 0; i < kChannels; ++i) {
    const ChannelAccumulator& ch = channels_[i];
    TrackingMetrics& tr = tables.tracking[i];
    tr.ISE = ch.squared.value(dt_);
    tr.IAE = ch.absolute.value(dt_);
    tr.ITAE = ch.time_weighted_absolute.value(dt_);
    tr.RMSE = span > 0.0 ? std::sqrt(tr.ISE / span) : 0.0;
    tr.max_abs = ch.max_abs;
    tr.final_abs = ch.last_abs;

    DisturbanceMetrics& di = tables.disturbance[i];
    const double spread = std::sqrt(ch.disturbance.sum_squared_deviation());
    // FIT is undefined for a constant disturbance: NaN, printed "n/a" (SPEC §7).
    di.FIT = spread > 0.0
                 ? 100.0 * (1.0 - std::sqrt(ch.sum_squared_estimate_error) / spread)
                 : std::numeric_limits<double>::quiet_NaN();
    di.RMSE = span > 0.0 ? std::sqrt(ch.squared_estimate_error.value(dt_) / span) : 0.0;
  }
  for (std::size_t j = 0; j < kInputs; ++j) {
    const InputAccumulator& in = inputs_[j];
    tables.control[j] = {in.total_variation, in.squared.value(dt_), in.max_abs};
  }
  return tables;
}

}  // namespace quadsim
