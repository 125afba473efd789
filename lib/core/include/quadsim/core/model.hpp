// Quadrotor plant model (SPEC §2): six decoupled double integrators with the
// rigid-body coupling of the rotational rows and thrust-vector translation.
#pragma once

#include <array>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

/// The coupling terms of the rotational rows, a1 dtheta dpsi, a2 dphi dpsi, a3 dphi dtheta.
template <class T>
using CouplingTermsOf = std::array<T, 3>;

/// T is double, or a lane type whose lane k is scenario k's (simd.hpp).
template <class T>
struct VehicleModelOf {
  T mass{};     // m [kg]
  T inverse_mass{};
  T gravity{};  // g [m/s^2]
  /// Effective coupling coefficients of the rotational rows: a1, a2, a3 of
  /// SPEC §2, plus (+1, -1, +1) for `coupling: as_printed` (the paper's Eq. (1)).
  std::array<T, 3> coupling{};
  /// Input gains b1 = l/Ix, b2 = l/Iy, b3 = 1/Iz.
  std::array<T, 3> input_gain{};

  static VehicleModelOf from_config(const VehicleConfig& config)
    requires simd::kScalar<T>
  {
    const auto [ix, iy, iz] = config.inertia;
    VehicleModelOf model;
    model.mass = config.mass;
    model.inverse_mass = 1.0 / config.mass;
    model.gravity = config.gravity;
    model.coupling = {(iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz};
    if (config.coupling == Coupling::as_printed) {
      model.coupling[0] += 1.0;
      model.coupling[1] -= 1.0;
      model.coupling[2] += 1.0;
    }
    model.input_gain = {config.arm_length / ix, config.arm_length / iy, 1.0 / iz};
    return model;
  }

  /// The lanes of the models of(0), of(1), ...
  template <class Of>
  static VehicleModelOf gather(Of&& of) {
    VehicleModelOf model;
    model.mass = simd::gather<T>([&](std::size_t k) { return of(k).mass; });
    model.inverse_mass = simd::gather<T>([&](std::size_t k) { return of(k).inverse_mass; });
    model.gravity = simd::gather<T>([&](std::size_t k) { return of(k).gravity; });
    for (std::size_t j = 0; j < 3; ++j) {
      model.coupling[j] = simd::gather<T>([&](std::size_t k) { return of(k).coupling[j]; });
      model.input_gain[j] = simd::gather<T>([&](std::size_t k) { return of(k).input_gain[j]; });
    }
    return model;
  }

  /// a1 dtheta dpsi, a2 dphi dpsi, a3 dphi dtheta of the rates v.
  [[nodiscard, gnu::always_inline]] CouplingTermsOf<T> coupling_terms(
      const PerChannelOf<T>& v) const {
    return {coupling[0] * v[1] * v[2], coupling[1] * v[0] * v[2], coupling[2] * v[0] * v[1]};
  }

  /// Nominal accelerations f_i(q, v, u) (SPEC §2 without d_i). The attitude enters
  /// only through cos(phi) cos(theta), computed once per stage by the caller.
  [[nodiscard, gnu::always_inline]] PerChannelOf<T> nominal_acceleration(
      const PerChannelOf<T>& v, const InputsOf<T>& u, T cos_phi_cos_theta) const {
    return nominal_acceleration(coupling_terms(v), u, cos_phi_cos_theta);
  }
  /// The same from the coupling terms of v, where another model's equal
  /// coefficients computed them from the same v (a batch's paper loop: the law's).
  [[nodiscard, gnu::always_inline]] PerChannelOf<T> nominal_acceleration(
      const CouplingTermsOf<T>& terms, const InputsOf<T>& u, T cos_phi_cos_theta) const {
    const T thrust_per_mass = u[kU1] * inverse_mass;
    // a1 dtheta dpsi + b1 U2, a2 dphi dpsi + b2 U3, a3 dphi dtheta + b3 U4,
    // ux U1/m, uy U1/m, cphi ctheta U1/m - g
    const T phi = terms[0] + input_gain[0] * u[kU2];
    const T theta = terms[1] + input_gain[1] * u[kU3];
    const T psi = terms[2] + input_gain[2] * u[kU4];
    const T x = u[kUx] * thrust_per_mass;
    const T y = u[kUy] * thrust_per_mass;
    const T z = cos_phi_cos_theta * thrust_per_mass - gravity;
    if constexpr (simd::kScalar<T>) {
      // Stored two channels at a time, as the observer's rows load them (simd.hpp).
      PerChannel f;
      simd::store(&f[0], simd::Double2{phi, theta});
      simd::store(&f[2], simd::Double2{psi, x});
      simd::store(&f[4], simd::Double2{y, z});
      return f;
    } else {
      return {phi, theta, psi, x, y, z};
    }
  }
};
using VehicleModel = VehicleModelOf<double>;

/// The horizontal components of the thrust direction of attitude (phi, theta, psi),
/// what the x and y rows multiply U1/m by in `horizontal: attitude` (SPEC §13.1):
/// cphi stheta cpsi + sphi spsi and cphi stheta spsi - sphi cpsi.
template <class T>
struct ThrustDirectionOf {
  T x{};
  T y{};
};
using ThrustDirection = ThrustDirectionOf<double>;

/// What the rows of f take from one attitude: cos(phi) cos(theta) (SPEC §2) and,
/// with kThrustDirection, the thrust direction (SPEC §13.1), from one set of sines
/// and cosines (the plant, the observer and delta share it where y = q).
template <class T>
struct AttitudeTermsOf {
  T cos_phi_cos_theta = simd::broadcast<T>(1.0);
  ThrustDirectionOf<T> direction{};  // attitude mode
};
using AttitudeTerms = AttitudeTermsOf<double>;
/// The terms of the attitude (phi, theta, psi) from its sines and cosines.
template <class T>
[[gnu::always_inline]] inline AttitudeTermsOf<T> attitude_terms(T s_phi, T s_theta, T s_psi,
                                                                T c_phi, T c_theta, T c_psi) {
  return {c_phi * c_theta,
          {c_phi * s_theta * c_psi + s_phi * s_psi, c_phi * s_theta * s_psi - s_phi * c_psi}};
}
/// The terms of the attitude (phi, theta, psi) whose sines and cosines are lanes 0-2 of
/// `trig` (attitude mode; sin_cos's lane 3 is free for another angle, psi_d's).
inline AttitudeTerms attitude_terms(const SinCos4& trig) {
  return attitude_terms(trig.sin[0], trig.sin[1], trig.sin[2], trig.cos[0], trig.cos[1],
                        trig.cos[2]);
}
/// The paper's cos(phi) cos(theta), both cosines in one evaluation, or with
/// kThrustDirection all of attitude mode's terms. A batch: each angle in all
/// lanes at once.
template <bool kThrustDirection, class T>
[[gnu::always_inline]] inline AttitudeTermsOf<T> attitude_terms(const PerChannelOf<T>& q) {
  if constexpr (!simd::kScalar<T>) {
    if constexpr (!kThrustDirection) {
      return {sin_cos(q[0]).cos * sin_cos(q[1]).cos};
    } else {
      const SinCosOf<T> phi = sin_cos(q[0]), theta = sin_cos(q[1]), psi = sin_cos(q[2]);
      return attitude_terms(phi.sin, theta.sin, psi.sin, phi.cos, theta.cos, psi.cos);
    }
  } else if constexpr (!kThrustDirection) {
    const SinCos2 tilt = sin_cos(simd::Double2{q[0], q[1]});
    return {tilt.cos[0] * tilt.cos[1], {}};
  } else {
    return attitude_terms(sin_cos({q[0], q[1], q[2], 0.0}));
  }
}

}  // namespace quadsim
