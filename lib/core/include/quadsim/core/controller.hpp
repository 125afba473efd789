// Backstepping sliding-mode controller (SPEC §5.1-§5.3).
#pragma once

#include <algorithm>
#include <cmath>

#include "quadsim/core/model.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

/// Reference r, dr, ddr and disturbance d of every channel at one instant.
struct Exogenous {
  PerChannel reference{};
  PerChannel reference_rate{};
  PerChannel reference_acceleration{};
  PerChannel disturbance{};
};

/// Why an evaluation of the law cannot continue (SPEC §5.3).
enum class ControlFailure { none, singular_attitude, zero_thrust };

inline constexpr double kMinCosPhiCosTheta = 1e-6;
inline constexpr double kMinThrust = 1e-9;  // [N]

/// sigma(s) of SPEC §5.1.
inline double switching_function(Switching kind, double s, double inverse_boundary_layer) {
  switch (kind) {
    case Switching::sign:
      return sign_of(s);
    case Switching::tanh:
      return std::tanh(s * inverse_boundary_layer);
    case Switching::sat:
      return std::clamp(s * inverse_boundary_layer, -1.0, 1.0);
  }
  return 0.0;
}

class SlidingModeController {
 public:
  SlidingModeController(const ControllerConfig& config, const VehicleModel& model)
      : config_(config),
        model_(model),
        inverse_boundary_layer_(1.0 / config.boundary_layer),
        compensation_weight_(config.compensation ? 1.0 : 0.0) {}

  /// Inputs from measured q, fed-back velocity v_bar, disturbance estimate d_hat
  /// and the references; `cos_phi_cos_theta` of the measured attitude. Writes the
  /// sliding variables s_i. Returns why the inversion failed, if it did.
  ControlFailure compute(const PerChannel& q, const PerChannel& v_bar,
                         const PerChannel& d_hat, const Exogenous& exo,
                         double cos_phi_cos_theta, Inputs& u, PerChannel& s) const {
    // a_i = ddr_i - c_i e2_i - k1_i sigma(s_i) - k2_i s_i - w d_hat_i   (SPEC §5.1)
    PerChannel a{};
    for (std::size_t i = 0; i < kChannels; ++i) {
      const double e1 = q[i] - exo.reference[i];
      const double e2 = v_bar[i] - exo.reference_rate[i];
      s[i] = e2 + config_.lambda[i] * e1;
      a[i] = exo.reference_acceleration[i] - config_.lambda[i] * e2 -
             config_.k1[i] * switching_function(config_.switching, s[i], inverse_boundary_layer_) -
             config_.k2[i] * s[i] - compensation_weight_ * d_hat[i];
    }
    // Inversion into inputs with v_bar in the coupling terms (SPEC §5.2).
    const auto& c = model_.coupling;
    const auto& b = model_.input_gain;
    u[kU2] = (a[0] - c[0] * v_bar[1] * v_bar[2]) / b[0];
    u[kU3] = (a[1] - c[1] * v_bar[0] * v_bar[2]) / b[1];
    u[kU4] = (a[2] - c[2] * v_bar[0] * v_bar[1]) / b[2];
    if (!(cos_phi_cos_theta > kMinCosPhiCosTheta)) return ControlFailure::singular_attitude;
    u[kU1] = model_.mass * (a[5] + model_.gravity) / cos_phi_cos_theta;
    if (!(std::abs(u[kU1]) >= kMinThrust)) return ControlFailure::zero_thrust;
    u[kUx] = model_.mass * a[3] / u[kU1];
    u[kUy] = model_.mass * a[4] / u[kU1];
    return ControlFailure::none;
  }

 private:
  ControllerConfig config_;
  VehicleModel model_;
  double inverse_boundary_layer_;
  double compensation_weight_;
};

}  // namespace quadsim
