// Backstepping sliding-mode controller (SPEC §5.1-§5.3), with the controller's own
// model of the vehicle (SPEC §13.4).
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "quadsim/core/command_filter.hpp"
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

/// tanh x = 1 - 2 / (exp(2x) + 1): one exp instead of std::tanh's expm1 path, a
/// third of the cost (the tanh law evaluates it 24 times a step). Its error is a
/// few 1e-16 absolute, which is what the law needs: sigma enters a_i as k1 sigma.
/// Saturates cleanly: exp overflow gives 1, underflow -1.
inline double fast_tanh(double x) { return 1.0 - 2.0 / (std::exp(2.0 * x) + 1.0); }

/// sigma(s) of SPEC §5.1, chosen at compile time so that the per-channel loop of
/// the law carries no branch on the kind.
template <Switching kKind>
inline double switching_function(double s, double inverse_boundary_layer) {
  if constexpr (kKind == Switching::sign) {
    return sign_of(s);
  } else if constexpr (kKind == Switching::tanh) {
    return fast_tanh(s * inverse_boundary_layer);
  } else {
    return std::clamp(s * inverse_boundary_layer, -1.0, 1.0);
  }
}

/// r, dr, ddr of one channel at one instant.
struct ChannelReference {
  double value = 0.0;
  double rate = 0.0;
  double acceleration = 0.0;
};

/// The roll and pitch references the attitude law tracks.
struct TiltReferences {
  ChannelReference phi;
  ChannelReference theta;
};

/// The paper's setting (`horizontal: virtual`): the phi and theta references are
/// the scenario's signals, whatever ux and uy are.
struct SignalTiltReferences {
  void operator()(double /*ux*/, double /*uy*/, TiltReferences& /*references*/) const {}
};

class SlidingModeController {
 public:
  /// `model` is the controller's own model of the vehicle (SPEC §13.4).
  SlidingModeController(const ControllerConfig& config, const VehicleModel& model)
      : config_(config),
        model_(model),
        inverse_input_gain_{1.0 / model.input_gain[0], 1.0 / model.input_gain[1],
                            1.0 / model.input_gain[2]},
        inverse_boundary_layer_(1.0 / config.boundary_layer),
        compensation_weight_(config.compensation ? 1.0 : 0.0) {}

  /// Inputs from measured q, fed-back velocity v_bar, disturbance estimate d_hat
  /// and the references; `cos_phi_cos_theta` of the measured attitude. Writes the
  /// sliding variables s_i. `tilt(ux, uy, references)` may replace the phi and
  /// theta references once the translational law has given ux, uy (SPEC §5.4;
  /// references holds the signals' values when it is called). Returns why the
  /// inversion failed, if it did.
  template <class Tilt = SignalTiltReferences>
  [[gnu::always_inline]] ControlFailure compute(const PerChannel& q, const PerChannel& v_bar, const PerChannel& d_hat,
                         const Exogenous& exo, double cos_phi_cos_theta, Inputs& u, PerChannel& s,
                         Tilt&& tilt = {}) const {
    switch (config_.switching) {
      case Switching::sign:
        return compute_with<Switching::sign>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
      case Switching::tanh:
        return compute_with<Switching::tanh>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
      case Switching::sat:
        return compute_with<Switching::sat>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
    }
    return ControlFailure::none;
  }

 private:
  /// a_i = ddr_i - c_i e2_i - k1_i sigma(s_i) - k2_i s_i - w d_hat_i   (SPEC §5.1)
  /// kLateAcceleration: ddr is added last, for the tilt channels of attitude mode,
  /// whose ddr (the filter's) is the last term to be known.
  template <Switching kKind, bool kLateAcceleration = false>
  [[gnu::always_inline]] double channel_law(std::size_t i, double q, double v_bar, double d_hat,
                                            double r, double dr, double ddr, double& s) const {
    const double e1 = q - r;
    const double e2 = v_bar - dr;
    s = e2 + config_.lambda[i] * e1;
    if constexpr (kLateAcceleration) {
      return -config_.lambda[i] * e2 -
             config_.k1[i] * switching_function<kKind>(s, inverse_boundary_layer_) -
             config_.k2[i] * s - compensation_weight_ * d_hat + ddr;
    } else {
      return ddr - config_.lambda[i] * e2 -
             config_.k1[i] * switching_function<kKind>(s, inverse_boundary_layer_) -
             config_.k2[i] * s - compensation_weight_ * d_hat;
    }
  }

  template <Switching kKind, class Tilt>
  [[gnu::always_inline]] ControlFailure compute_with(const PerChannel& q, const PerChannel& v_bar,
                                                     const PerChannel& d_hat, const Exogenous& exo,
                                                     double cos_phi_cos_theta, Inputs& u,
                                                     PerChannel& s, Tilt& tilt) const {
    constexpr bool kSignalTilt = std::is_same_v<std::remove_cvref_t<Tilt>, SignalTiltReferences>;
    PerChannel a;  // every channel is set below before it is read
    // The paper's setting: every reference is a signal, one loop over the channels.
    // Attitude mode: the translational channels first, as their ux, uy set the tilt.
    for (std::size_t i = kSignalTilt ? 0 : 3; i < kChannels; ++i) {
      a[i] = channel_law<kKind>(i, q[i], v_bar[i], d_hat[i], exo.reference[i],
                                exo.reference_rate[i], exo.reference_acceleration[i], s[i]);
    }
    // Inversion into inputs with v_bar in the coupling terms (SPEC §5.2).
    if (!(cos_phi_cos_theta > kMinCosPhiCosTheta)) return ControlFailure::singular_attitude;
    const double vertical_acceleration = a[5] + model_.gravity;
    // Attitude mode: m / U1 = cos(phi) cos(theta) / (a_z + g), whose division does
    // not wait for the attitude's cosines (they start the chain that sets the tilt).
    const double inverse_vertical_acceleration = kSignalTilt ? 0.0 : 1.0 / vertical_acceleration;
    u[kU1] = model_.mass * vertical_acceleration / cos_phi_cos_theta;
    if (!(std::abs(u[kU1]) >= kMinThrust)) return ControlFailure::zero_thrust;
    const double mass_per_thrust = kSignalTilt ? model_.mass / u[kU1]
                                               : cos_phi_cos_theta * inverse_vertical_acceleration;
    u[kUx] = a[3] * mass_per_thrust;
    u[kUy] = a[4] * mass_per_thrust;

    if constexpr (!kSignalTilt) {
      TiltReferences references{
          {exo.reference[0], exo.reference_rate[0], exo.reference_acceleration[0]},
          {exo.reference[1], exo.reference_rate[1], exo.reference_acceleration[1]}};
      tilt(u[kUx], u[kUy], references);
      a[0] = channel_law<kKind, true>(0, q[0], v_bar[0], d_hat[0], references.phi.value,
                                      references.phi.rate, references.phi.acceleration, s[0]);
      a[1] = channel_law<kKind, true>(1, q[1], v_bar[1], d_hat[1], references.theta.value,
                                      references.theta.rate, references.theta.acceleration, s[1]);
      a[2] = channel_law<kKind>(2, q[2], v_bar[2], d_hat[2], exo.reference[2],
                                exo.reference_rate[2], exo.reference_acceleration[2], s[2]);
    }
    const auto& c = model_.coupling;
    const auto& inverse_b = inverse_input_gain_;
    u[kU2] = (a[0] - c[0] * v_bar[1] * v_bar[2]) * inverse_b[0];
    u[kU3] = (a[1] - c[1] * v_bar[0] * v_bar[2]) * inverse_b[1];
    u[kU4] = (a[2] - c[2] * v_bar[0] * v_bar[1]) * inverse_b[2];
    return ControlFailure::none;
  }

  ControllerConfig config_;
  VehicleModel model_;
  std::array<double, 3> inverse_input_gain_;  // 1/b1, 1/b2, 1/b3
  double inverse_boundary_layer_;
  double compensation_weight_;
};

}  // namespace quadsim
