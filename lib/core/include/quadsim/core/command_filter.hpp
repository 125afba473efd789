// `horizontal: attitude` (SPEC §5.4, §13.1, §13.3): the roll and pitch commands
// that turn the position law's desired ux, uy into a tilt, and the critically
// damped second-order filter per angle that makes them smooth references
// (r, dr, ddr) for the attitude law.
#pragma once

#include <algorithm>
#include <cmath>

#include "quadsim/core/arcsine.hpp"
#include "quadsim/core/exponential.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

struct TiltCommand {
  double phi = 0.0;    // phi_c [rad]
  double theta = 0.0;  // theta_c [rad]
};

/// cos and sin of the yaw reference psi_d, by which the tilt commands turn ux, uy.
struct YawRotation {
  double cos = 1.0;
  double sin = 0.0;
};

/// phi_c = asin(clamp(ux s_psi - uy c_psi)), theta_c = asin(clamp((ux c_psi + uy s_psi) /
/// cos phi_c)) with psi_d the yaw reference; theta_c divides by the cosine of phi_c
/// before the tilt limit, then both are clamped to +-max_tilt (SPEC §5.4, §13.1).
[[gnu::always_inline]] inline TiltCommand tilt_command(double ux, double uy, const YawRotation& yaw,
                                                     double max_tilt) {
  const double c_psi = yaw.cos, s_psi = yaw.sin;
  const double sin_phi = std::clamp(ux * s_psi - uy * c_psi, -1.0, 1.0);
  const double cos_phi_sq = (1.0 - sin_phi) * (1.0 + sin_phi);
  const double w = ux * c_psi + uy * s_psi;
  const double sin_theta = std::clamp(w / std::sqrt(cos_phi_sq), -1.0, 1.0);
  // Both arcsines in one evaluation (arcsine.hpp): phi_c waits for theta_c's
  // argument, which the rotor commands wait for anyway. theta_c's polynomial
  // starts from w^2 / cos^2 phi_c while the square root and its division run.
  const simd::Double2 tilt = arcsine(simd::Double2{sin_phi, sin_theta},
                                     simd::Double2{sin_phi * sin_phi, w * w / cos_phi_sq});
  return {std::clamp(tilt[0], -max_tilt, max_tilt), std::clamp(tilt[1], -max_tilt, max_tilt)};
}

/// One angle's filter state a_f, da_f.
struct FilterState {
  double value = 0.0;
  double rate = 0.0;
};

/// The filter of one angle with natural frequency omega_f:
///   dd a_f = omega_f^2 (a_c - a_f) - 2 omega_f da_f.
class CommandFilter {
 public:
  explicit CommandFilter(double omega)
      : omega_(omega), omega_sq_(omega * omega), two_omega_(2.0 * omega) {}

  /// dd a_f, which is also the reference's second derivative r_a''.
  [[nodiscard]] double acceleration(const FilterState& state, double command) const {
    return omega_sq_ * (command - state.value) - two_omega_ * state.rate;
  }

  /// Exact step over Ts with the command held (SPEC §13.3): with eps = a_f - a_c,
  /// B = da_f + omega_f eps, E = exp(-omega_f Ts):
  /// a_f <- a_c + (eps + B Ts) E,  da_f <- (da_f - omega_f B Ts) E.
  [[nodiscard]] FilterState zero_order_hold_step(const FilterState& state, double command,
                                                 double sample_time) const {
    const double eps = state.value - command;
    const double b = state.rate + omega_ * eps;
    const double decay = exponential(-omega_ * sample_time);
    return {command + (eps + b * sample_time) * decay,
            (state.rate - omega_ * b * sample_time) * decay};
  }

 private:
  double omega_, omega_sq_, two_omega_;
};

}  // namespace quadsim
