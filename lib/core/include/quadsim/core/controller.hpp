// Backstepping sliding-mode controller (SPEC §5.1-§5.3), with the controller's own
// model of the vehicle (SPEC §13.4).
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "quadsim/core/command_filter.hpp"
#include "quadsim/core/exponential.hpp"
#include "quadsim/core/model.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simd.hpp"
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

/// tanh x = 1 - 2 / (exp(2x) + 1) of both lanes: one exp (exponential.hpp) and a
/// division, a fifth of the cost of SLEEF's tanh (docs/design.md, "Elementary
/// functions"; the tanh law evaluates it 24 times a step), with its guarantee:
/// plain IEEE arithmetic whose value does not depend on the lane. Its error is a
/// few 1e-16 absolute, which is what the law needs: sigma enters a_i as k1 sigma.
/// Saturates cleanly: exp overflow gives 1, underflow -1.
inline simd::Double2 fast_tanh(simd::Double2 x) {
  return 1.0 - 2.0 / (exponential(2.0 * x) + 1.0);
}

/// sigma(s) of SPEC §5.1 for two channels, chosen at compile time so that the law
/// carries no branch on the kind.
template <Switching kKind>
inline simd::Double2 switching_function(simd::Double2 s, double inverse_boundary_layer) {
  if constexpr (kKind == Switching::sign) {
    return simd::Double2{sign_of(s[0]), sign_of(s[1])};
  } else if constexpr (kKind == Switching::tanh) {
    return fast_tanh(s * inverse_boundary_layer);
  } else {
    const simd::Double2 z = s * inverse_boundary_layer;
    return simd::Double2{std::clamp(z[0], -1.0, 1.0), std::clamp(z[1], -1.0, 1.0)};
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
  /// r, dr, ddr of channel i's signals.
  [[gnu::always_inline]] static ChannelReference signal_reference(const Exogenous& exo,
                                                                  std::size_t i) {
    return {exo.reference[i], exo.reference_rate[i], exo.reference_acceleration[i]};
  }

  /// Channels i and i + 1 of SPEC §5.1, one switching evaluation for both:
  ///   s_i = e2_i + c_i e1_i,  a_i = ddr_i - c_i e2_i - k1_i sigma(s_i) - k2_i s_i - w d_hat_i
  /// kLateAcceleration: ddr is added last, for the tilt channels of attitude mode,
  /// whose ddr (the filter's) is the last term to be known.
  template <Switching kKind, bool kLateAcceleration = false>
  [[gnu::always_inline]] void channel_pair(std::size_t i, const PerChannel& q,
                                           const PerChannel& v_bar, const PerChannel& d_hat,
                                           const ChannelReference& first,
                                           const ChannelReference& second, PerChannel& a,
                                           PerChannel& s) const {
    const ChannelReference* const reference[2] = {&first, &second};
    double e2[2];
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t c = i + k;
      const double e1 = q[c] - reference[k]->value;
      e2[k] = v_bar[c] - reference[k]->rate;
      s[c] = e2[k] + config_.lambda[c] * e1;
    }
    const simd::Double2 sigma =
        switching_function<kKind>(simd::Double2{s[i], s[i + 1]}, inverse_boundary_layer_);
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t c = i + k;
      const double ddr = reference[k]->acceleration;
      if constexpr (kLateAcceleration) {
        a[c] = -config_.lambda[c] * e2[k] - config_.k1[c] * sigma[k] - config_.k2[c] * s[c] -
               compensation_weight_ * d_hat[c] + ddr;
      } else {
        a[c] = ddr - config_.lambda[c] * e2[k] - config_.k1[c] * sigma[k] -
               config_.k2[c] * s[c] - compensation_weight_ * d_hat[c];
      }
    }
  }

  template <Switching kKind, class Tilt>
  [[gnu::always_inline]] ControlFailure compute_with(const PerChannel& q, const PerChannel& v_bar,
                                                     const PerChannel& d_hat, const Exogenous& exo,
                                                     double cos_phi_cos_theta, Inputs& u,
                                                     PerChannel& s, Tilt& tilt) const {
    constexpr bool kSignalTilt = std::is_same_v<std::remove_cvref_t<Tilt>, SignalTiltReferences>;
    PerChannel a;  // every channel is set below before it is read
    // The paper's setting: every reference is a signal. Attitude mode: the yaw and
    // translational channels first, as ux, uy set the tilt.
    for (std::size_t i = kSignalTilt ? 0 : 2; i < kChannels; i += 2) {
      channel_pair<kKind>(i, q, v_bar, d_hat, signal_reference(exo, i),
                          signal_reference(exo, i + 1), a, s);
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
      channel_pair<kKind, true>(0, q, v_bar, d_hat, references.phi, references.theta, a, s);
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
