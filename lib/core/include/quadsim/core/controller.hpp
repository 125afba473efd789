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
template <class T>
struct ExogenousOf {
  PerChannelOf<T> reference{};
  PerChannelOf<T> reference_rate{};
  PerChannelOf<T> reference_acceleration{};
  PerChannelOf<T> disturbance{};
};
using Exogenous = ExogenousOf<double>;

/// Why an evaluation of the law cannot continue (SPEC §5.3).
enum class ControlFailure { none, singular_attitude, zero_thrust };

/// The lanes of a batch whose evaluation failed, and why (SPEC §5.3), bit k
/// lane k's (simd::LaneBits: on AVX-512F the comparisons' own mask registers); a
/// lane with a singular attitude is not also counted for its thrust.
struct LaneFailures {
  simd::LaneBits singular_attitude = 0;
  simd::LaneBits zero_thrust = 0;
  [[nodiscard]] bool any() const { return (singular_attitude | zero_thrust) != 0; }
  [[nodiscard]] ControlFailure at(std::size_t k) const {
    if (((singular_attitude >> k) & 1U) != 0) return ControlFailure::singular_attitude;
    if (((zero_thrust >> k) & 1U) != 0) return ControlFailure::zero_thrust;
    return ControlFailure::none;
  }
};
/// What an evaluation returns: the failure of a single run, the failed lanes of a batch.
template <class T>
using FailureOf = std::conditional_t<simd::kScalar<T>, ControlFailure, LaneFailures>;

inline constexpr double kMinCosPhiCosTheta = 1e-6;
inline constexpr double kMinThrust = 1e-9;  // [N]

/// tanh x = 1 - 2 / (exp(2x) + 1) of every lane: one exp (exponential.hpp) and a
/// division, a fifth of the cost of SLEEF's tanh (docs/design.md, "Elementary
/// functions"; the tanh law evaluates it 24 times a step), with its guarantee:
/// plain IEEE arithmetic whose value does not depend on the lane. Its error is a
/// few 1e-16 absolute, which is what the law needs: sigma enters a_i as k1 sigma.
/// Saturates cleanly: exp overflow gives 1, underflow -1.
template <class V>
[[gnu::always_inline]] inline V fast_tanh(V x) {
  return 1.0 - 2.0 / (exponential(2.0 * x) + 1.0);
}

/// sigma(s) of SPEC §5.1 lane by lane, chosen at compile time so that the law
/// carries no branch on the kind.
template <Switching kKind, class V>
[[gnu::always_inline]] inline V switching_function(V s, V inverse_boundary_layer) {
  if constexpr (kKind == Switching::sign && std::is_same_v<V, simd::Double2>) {
    return V{sign_of(s[0]), sign_of(s[1])};  // two scalar signs: fewer operations than the masks
  } else if constexpr (kKind == Switching::sign) {
    return sign_of(s);
  } else if constexpr (kKind == Switching::tanh) {
    return fast_tanh(s * inverse_boundary_layer);
  } else {
    return simd::clamp_of(s * inverse_boundary_layer, -1.0, 1.0);
  }
}

/// r, dr, ddr of one channel at one instant.
template <class T>
struct ChannelReferenceOf {
  T value{};
  T rate{};
  T acceleration{};
};
using ChannelReference = ChannelReferenceOf<double>;

/// The roll and pitch references the attitude law tracks.
template <class T>
struct TiltReferencesOf {
  ChannelReferenceOf<T> phi;
  ChannelReferenceOf<T> theta;
};
using TiltReferences = TiltReferencesOf<double>;

/// The paper's setting (`horizontal: virtual`): the phi and theta references are
/// the scenario's signals, whatever ux and uy are.
struct SignalTiltReferences {
  template <class T>
  void operator()(T /*ux*/, T /*uy*/, TiltReferencesOf<T>& /*references*/) const {}
};

/// T is double (one scenario) or a lane type whose lane k is scenario k's
/// (simd.hpp); a batch's scenarios share the switching law (batch_key).
template <class T>
class SlidingModeControllerOf {
 public:
  /// `model` is the controller's own model of the vehicle (SPEC §13.4).
  SlidingModeControllerOf(const ControllerConfig& config, const VehicleModel& model)
    requires simd::kScalar<T>
      : config_(config),
        lambda_(config.lambda),
        k1_(config.k1),
        k2_(config.k2),
        model_(model),
        inverse_input_gain_{1.0 / model.input_gain[0], 1.0 / model.input_gain[1],
                            1.0 / model.input_gain[2]},
        inverse_boundary_layer_(1.0 / config.boundary_layer),
        compensation_weight_(config.compensation ? 1.0 : 0.0),
        compensates_everywhere_(config.compensation) {}

  /// The lanes of the controllers of(0), of(1), ... (single-run controllers).
  template <class Of>
  static SlidingModeControllerOf gather(Of&& of) {
    SlidingModeControllerOf out(of(0).config_);
    const auto lanes = [&](auto member) {
      return simd::gather<T>([&](std::size_t k) { return member(of(k)); });
    };
    for (std::size_t c = 0; c < kChannels; ++c) {
      out.lambda_[c] = lanes([c](const auto& one) { return one.lambda_[c]; });
      out.k1_[c] = lanes([c](const auto& one) { return one.k1_[c]; });
      out.k2_[c] = lanes([c](const auto& one) { return one.k2_[c]; });
    }
    out.model_ = VehicleModelOf<T>::gather([&](std::size_t k) -> const VehicleModel& {
      return of(k).model_;
    });
    for (std::size_t j = 0; j < 3; ++j) {
      out.inverse_input_gain_[j] =
          lanes([j](const auto& one) { return one.inverse_input_gain_[j]; });
    }
    out.inverse_boundary_layer_ = lanes([](const auto& one) { return one.inverse_boundary_layer_; });
    out.compensation_weight_ = lanes([](const auto& one) { return one.compensation_weight_; });
    out.compensates_everywhere_ = simd::all(out.compensation_weight_ == 1.0);
    return out;
  }

  [[nodiscard]] Switching switching() const { return config_.switching; }
  /// Whether every lane feeds d_hat back (w = 1, SPEC §5.1).
  [[nodiscard]] bool compensates_everywhere() const { return compensates_everywhere_; }
  /// The controller's own model of the vehicle (SPEC §13.4).
  [[nodiscard]] const VehicleModelOf<T>& model() const { return model_; }

  /// Inputs from measured q, fed-back velocity v_bar, disturbance estimate d_hat
  /// and the references; `cos_phi_cos_theta` of the measured attitude. Writes the
  /// sliding variables s_i. `tilt(ux, uy, references)` may replace the phi and
  /// theta references once the translational law has given ux, uy (SPEC §5.4;
  /// references holds the signals' values when it is called). Returns why the
  /// inversion failed, if it did (a batch: in which lanes; it computes on).
  template <class Tilt = SignalTiltReferences, class Exo = ExogenousOf<T>>
  [[gnu::always_inline]] FailureOf<T> compute(const PerChannelOf<T>& q,
                                              const PerChannelOf<T>& v_bar,
                                              const PerChannelOf<T>& d_hat,
                                              const Exo& exo, T cos_phi_cos_theta,
                                              InputsOf<T>& u, PerChannelOf<T>& s,
                                              Tilt&& tilt = {}) const {
    switch (config_.switching) {
      case Switching::sign:
        return compute_with<Switching::sign>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
      case Switching::tanh:
        return compute_with<Switching::tanh>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
      case Switching::sat:
        return compute_with<Switching::sat>(q, v_bar, d_hat, exo, cos_phi_cos_theta, u, s, tilt);
    }
    return {};
  }

 private:
  template <class>
  friend class SlidingModeControllerOf;
  /// The switching law and the attitude mode's settings of lane 0; the gains are set after.
  explicit SlidingModeControllerOf(const ControllerConfig& config) : config_(config) {}

  /// r, dr, ddr of channel i's signals (the lanes' own, or one set for all).
  template <class Exo>
  [[gnu::always_inline]] static ChannelReferenceOf<T> signal_reference(const Exo& exo,
                                                                       std::size_t i) {
    return {simd::lanes_of<T>(exo.reference[i]), simd::lanes_of<T>(exo.reference_rate[i]),
            simd::lanes_of<T>(exo.reference_acceleration[i])};
  }

  /// Channels i and i + 1 of SPEC §5.1, one switching evaluation for both:
  ///   s_i = e2_i + c_i e1_i,  a_i = ddr_i - c_i e2_i - k1_i sigma(s_i) - k2_i s_i - w d_hat_i
  /// kLateAcceleration: ddr is added last, for the tilt channels of attitude mode,
  /// whose ddr (the filter's) is the last term to be known.
  /// kCompensated: w = 1 in every lane, so that w d_hat_i is d_hat_i itself (1 x is x).
  template <Switching kKind, bool kLateAcceleration = false, bool kCompensated = false>
  [[gnu::always_inline]] void channel_pair(std::size_t i, const PerChannelOf<T>& q,
                                           const PerChannelOf<T>& v_bar,
                                           const PerChannelOf<T>& d_hat,
                                           const ChannelReferenceOf<T>& first,
                                           const ChannelReferenceOf<T>& second,
                                           PerChannelOf<T>& a, PerChannelOf<T>& s) const {
    const ChannelReferenceOf<T>* const reference[2] = {&first, &second};
    T e2[2];
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t c = i + k;
      const T e1 = q[c] - reference[k]->value;
      e2[k] = v_bar[c] - reference[k]->rate;
      s[c] = e2[k] + lambda_[c] * e1;
    }
    T sigma[2];
    if constexpr (simd::kScalar<T>) {  // both channels in one evaluation
      const simd::Double2 both = switching_function<kKind>(
          simd::Double2{s[i], s[i + 1]}, simd::broadcast<simd::Double2>(inverse_boundary_layer_));
      sigma[0] = both[0];
      sigma[1] = both[1];
    } else {
      sigma[0] = switching_function<kKind>(s[i], inverse_boundary_layer_);
      sigma[1] = switching_function<kKind>(s[i + 1], inverse_boundary_layer_);
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t c = i + k;
      const T ddr = reference[k]->acceleration;
      const T compensation = kCompensated ? d_hat[c] : compensation_weight_ * d_hat[c];
      if constexpr (kLateAcceleration) {
        a[c] = -lambda_[c] * e2[k] - k1_[c] * sigma[k] - k2_[c] * s[c] - compensation + ddr;
      } else {
        a[c] = ddr - lambda_[c] * e2[k] - k1_[c] * sigma[k] - k2_[c] * s[c] - compensation;
      }
    }
  }

 public:
  /// compute() for the switching law kKind, which must be switching(): a caller
  /// that chose it once specialises its whole evaluation on it; with kCompensated
  /// (compensates_everywhere()) on w = 1 as well. `coupling`, if given, gets the
  /// coupling terms of the inversion, a_j v_bar v_bar (VehicleModelOf::coupling_terms).
  template <Switching kKind, bool kCompensated = false, class Tilt, class Exo = ExogenousOf<T>>
  [[gnu::always_inline]] FailureOf<T> compute_with(const PerChannelOf<T>& q,
                                                   const PerChannelOf<T>& v_bar,
                                                   const PerChannelOf<T>& d_hat,
                                                   const Exo& exo, T cos_phi_cos_theta,
                                                   InputsOf<T>& u, PerChannelOf<T>& s,
                                                   Tilt& tilt,
                                                   CouplingTermsOf<T>* coupling = nullptr) const {
    constexpr bool kSignalTilt = std::is_same_v<std::remove_cvref_t<Tilt>, SignalTiltReferences>;
    PerChannelOf<T> a;  // every channel is set below before it is read
    // The paper's setting: every reference is a signal. Attitude mode: the yaw and
    // translational channels first, as ux, uy set the tilt.
    for (std::size_t i = kSignalTilt ? 0 : 2; i < kChannels; i += 2) {
      channel_pair<kKind, false, kCompensated>(i, q, v_bar, d_hat, signal_reference(exo, i),
                                               signal_reference(exo, i + 1), a, s);
    }
    // Inversion into inputs with v_bar in the coupling terms (SPEC §5.2). A
    // single run stops at a failure; a batch computes on and reports the lanes.
    FailureOf<T> failure{};
    if constexpr (simd::kScalar<T>) {
      if (!(cos_phi_cos_theta > kMinCosPhiCosTheta)) return ControlFailure::singular_attitude;
    } else {
      failure.singular_attitude = simd::lanes_not_above(cos_phi_cos_theta, kMinCosPhiCosTheta);
    }
    const T vertical_acceleration = a[5] + model_.gravity;
    // Attitude mode: m / U1 = cos(phi) cos(theta) / (a_z + g), whose division does
    // not wait for the attitude's cosines (they start the chain that sets the tilt).
    const T inverse_vertical_acceleration = kSignalTilt ? T{} : 1.0 / vertical_acceleration;
    u[kU1] = model_.mass * vertical_acceleration / cos_phi_cos_theta;
    if constexpr (simd::kScalar<T>) {
      if (!(std::abs(u[kU1]) >= kMinThrust)) return ControlFailure::zero_thrust;
    } else {
      failure.zero_thrust = static_cast<simd::LaneBits>(
          simd::lanes_not_at_least(simd::abs_of(u[kU1]), kMinThrust) &
          ~failure.singular_attitude);
    }
    const T mass_per_thrust = kSignalTilt ? model_.mass / u[kU1]
                                          : cos_phi_cos_theta * inverse_vertical_acceleration;
    u[kUx] = a[3] * mass_per_thrust;
    u[kUy] = a[4] * mass_per_thrust;

    if constexpr (!kSignalTilt) {
      TiltReferencesOf<T> references{signal_reference(exo, 0), signal_reference(exo, 1)};
      tilt(u[kUx], u[kUy], references);
      channel_pair<kKind, true, kCompensated>(0, q, v_bar, d_hat, references.phi,
                                              references.theta, a, s);
    }
    const CouplingTermsOf<T> terms = model_.coupling_terms(v_bar);
    const auto& inverse_b = inverse_input_gain_;
    u[kU2] = (a[0] - terms[0]) * inverse_b[0];
    u[kU3] = (a[1] - terms[1]) * inverse_b[1];
    u[kU4] = (a[2] - terms[2]) * inverse_b[2];
    if (coupling != nullptr) *coupling = terms;
    return failure;
  }

 private:
  ControllerConfig config_;  // the switching law; attitude mode's settings
  PerChannelOf<T> lambda_{}, k1_{}, k2_{};
  VehicleModelOf<T> model_;
  std::array<T, 3> inverse_input_gain_{};  // 1/b1, 1/b2, 1/b3
  T inverse_boundary_layer_{};
  T compensation_weight_{};
  bool compensates_everywhere_ = false;
};
using SlidingModeController = SlidingModeControllerOf<double>;

}  // namespace quadsim
