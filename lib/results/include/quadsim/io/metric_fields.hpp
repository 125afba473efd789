// The metric tables' field names (SPEC §9) and where each value lives in the
// core's structs: the one list that the text formats (metrics_format) and the
// HDF5 compound tables (result_file) both read.
#pragma once

#include <array>
#include <string_view>

#include "quadsim/core/metrics.hpp"

namespace quadsim::io {

template <class Metrics>
struct MetricField {
  std::string_view name;
  double Metrics::*member;
};

inline constexpr std::array<MetricField<TrackingMetrics>, 6> kTrackingFields = {{
    {"ISE", &TrackingMetrics::ISE},
    {"IAE", &TrackingMetrics::IAE},
    {"ITAE", &TrackingMetrics::ITAE},
    {"RMSE", &TrackingMetrics::RMSE},
    {"max_abs", &TrackingMetrics::max_abs},
    {"final_abs", &TrackingMetrics::final_abs},
}};
inline constexpr std::array<MetricField<DisturbanceMetrics>, 4> kDisturbanceFields = {{
    {"FIT", &DisturbanceMetrics::FIT},
    {"RMSE", &DisturbanceMetrics::RMSE},
    {"FIT_lumped", &DisturbanceMetrics::FIT_lumped},  // SPEC §13.7
    {"RMSE_lumped", &DisturbanceMetrics::RMSE_lumped},
}};
inline constexpr std::array<MetricField<ControlMetrics>, 3> kControlFields = {{
    {"total_variation", &ControlMetrics::total_variation},
    {"energy", &ControlMetrics::energy},
    {"max_abs", &ControlMetrics::max_abs},
}};
/// /metrics/actuators (SPEC §13.2), one row per rotor; only with rotors.
inline constexpr std::array<MetricField<ActuatorMetrics>, 3> kActuatorFields = {{
    {"saturated_time", &ActuatorMetrics::saturated_time},
    {"max_speed", &ActuatorMetrics::max_speed},
    {"mean_speed", &ActuatorMetrics::mean_speed},
}};
inline constexpr std::array<std::string_view, 4> kRotorNames = {"w1", "w2", "w3", "w4"};

}  // namespace quadsim::io
