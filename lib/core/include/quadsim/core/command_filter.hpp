// `horizontal: attitude` (SPEC §5.4, §13.1, §13.3): the roll and pitch commands
// that turn the position law's desired ux, uy into a tilt, and the critically
// damped second-order filter per angle that makes them smooth references
// (r, dr, ddr) for the attitude law.
#pragma once

#include <cmath>

#include "quadsim/core/arcsine.hpp"
#include "quadsim/core/exponential.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"

namespace quadsim {

/// T is double or a lane type (simd.hpp), lane k scenario k's.
template <class T>
struct TiltCommandOf {
  T phi{};    // phi_c [rad]
  T theta{};  // theta_c [rad]
};
using TiltCommand = TiltCommandOf<double>;

/// cos and sin of the yaw reference psi_d, by which the tilt commands turn ux, uy.
template <class T>
struct YawRotationOf {
  T cos = simd::broadcast<T>(1.0);
  T sin{};
};
using YawRotation = YawRotationOf<double>;

/// psi_d's rotation in every lane of a batch.
template <class T>
[[gnu::always_inline]] inline YawRotationOf<T> yaw_rotation(T psi_d) {
  const SinCosOf<T> trig = sin_cos(psi_d);
  return {trig.cos, trig.sin};
}

/// phi_c = asin(clamp(ux s_psi - uy c_psi)), theta_c = asin(clamp((ux c_psi + uy s_psi) /
/// cos phi_c)) with psi_d the yaw reference; theta_c divides by the cosine of phi_c
/// before the tilt limit, then both are clamped to +-max_tilt (SPEC §5.4, §13.1).
template <class T>
[[gnu::always_inline]] inline TiltCommandOf<T> tilt_command(T ux, T uy,
                                                          const YawRotationOf<T>& yaw,
                                                          T max_tilt) {
  const T c_psi = yaw.cos, s_psi = yaw.sin;
  const T sin_phi = simd::clamp_of(ux * s_psi - uy * c_psi, -1.0, 1.0);
  const T cos_phi_sq = (1.0 - sin_phi) * (1.0 + sin_phi);
  const T w = ux * c_psi + uy * s_psi;
  const T sin_theta = simd::clamp_of(w / simd::sqrt_of(cos_phi_sq), -1.0, 1.0);
  // A single run: both arcsines in one evaluation (arcsine.hpp): phi_c waits for
  // theta_c's argument, which the rotor commands wait for anyway. theta_c's
  // polynomial starts from w^2 / cos^2 phi_c while the square root and its
  // division run. A batch: each angle in all lanes at once, the same operations.
  T phi, theta;
  if constexpr (simd::kScalar<T>) {
    const simd::Double2 tilt = arcsine(simd::Double2{sin_phi, sin_theta},
                                       simd::Double2{sin_phi * sin_phi, w * w / cos_phi_sq});
    phi = tilt[0];
    theta = tilt[1];
  } else {
    phi = arcsine(sin_phi, sin_phi * sin_phi);
    theta = arcsine(sin_theta, w * w / cos_phi_sq);
  }
  // max_tilt > 0 (SPEC §13.1).
  return {simd::clamp_lanes<T>(phi, -max_tilt, max_tilt),
          simd::clamp_lanes<T>(theta, -max_tilt, max_tilt)};
}

/// One angle's filter state a_f, da_f.
template <class T>
struct FilterStateOf {
  T value{};
  T rate{};
};
using FilterState = FilterStateOf<double>;

/// The filter of one angle with natural frequency omega_f:
///   dd a_f = omega_f^2 (a_c - a_f) - 2 omega_f da_f.
template <class T>
class CommandFilterOf {
 public:
  CommandFilterOf() = default;  // a batch's before gather() fills it
  explicit CommandFilterOf(double omega)
    requires simd::kScalar<T>
      : omega_(omega), omega_sq_(omega * omega), two_omega_(2.0 * omega) {}
  /// The lanes of the single-run filters of(0), of(1), ...
  template <class Of>
  static CommandFilterOf gather(Of&& of) {
    CommandFilterOf out;
    out.omega_ = simd::gather<T>([&](std::size_t k) { return of(k).omega_; });
    out.omega_sq_ = simd::gather<T>([&](std::size_t k) { return of(k).omega_sq_; });
    out.two_omega_ = simd::gather<T>([&](std::size_t k) { return of(k).two_omega_; });
    return out;
  }

  /// dd a_f, which is also the reference's second derivative r_a''.
  [[nodiscard]] T acceleration(const FilterStateOf<T>& state, T command) const {
    return omega_sq_ * (command - state.value) - two_omega_ * state.rate;
  }

  /// Exact step over Ts with the command held (SPEC §13.3): with eps = a_f - a_c,
  /// B = da_f + omega_f eps, E = exp(-omega_f Ts):
  /// a_f <- a_c + (eps + B Ts) E,  da_f <- (da_f - omega_f B Ts) E.
  [[nodiscard]] FilterStateOf<T> zero_order_hold_step(const FilterStateOf<T>& state, T command,
                                                      double sample_time) const {
    const T eps = state.value - command;
    const T b = state.rate + omega_ * eps;
    const T decay = exponential(-omega_ * sample_time);
    return {command + (eps + b * sample_time) * decay,
            (state.rate - omega_ * b * sample_time) * decay};
  }

 private:
  template <class>
  friend class CommandFilterOf;
  T omega_{}, omega_sq_{}, two_omega_{};
};
using CommandFilter = CommandFilterOf<double>;

}  // namespace quadsim
