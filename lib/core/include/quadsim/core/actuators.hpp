// Rotors (SPEC §13.2): the mixer M from rotor thrusts to (U1, U2, U3, U4), its
// inverse for the commanded inputs, the speed clamp and the first-order motor lag.
// Kept apart from the law that asks for the inputs, as PX4's control allocation is.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

inline constexpr std::size_t kRotors = 4;
using RotorValues = std::array<double, kRotors>;
/// The four inputs a mixer produces: U1 thrust, U2, U3, U4 torques.
using MixedInputs = std::array<double, kRotors>;

/// The rotor speeds the law asks for, and which of them the limits clamped.
struct RotorCommand {
  RotorValues speed{};                    // omega_c [rad/s]
  std::array<bool, kRotors> clamped{};    // f_c / k_f strictly outside [min^2, max^2]
};

class RotorSet {
 public:
  explicit RotorSet(const ActuatorConfig& config);

  // command(), applied() and lag_rate() run at every right-hand-side evaluation:
  // inline, so that the caller keeps its values in registers across them. They
  // multiply by 1/k_f and 1/tau_m rather than divide: the rotor speeds end a
  // stage's longest chain of dependent operations.

  /// f_c = M^-1 U_c, omega_c,i = sqrt(clamp(f_c,i / k_f, min^2, max^2)).
  [[nodiscard]] RotorCommand command(const MixedInputs& commanded) const {
    RotorCommand out;
    command(commanded, out);
    return out;
  }
  /// The same, written into `out` (where the loop keeps it: a copy of the flags
  /// would read four byte stores as one word, which stalls until they retire).
  void command(const MixedInputs& commanded, RotorCommand& out) const {
    RotorValues speed_sq;
    for (std::size_t i = 0; i < kRotors; ++i) {
      double thrust = 0.0;
      for (std::size_t j = 0; j < kRotors; ++j) thrust += inverse_mixer_[i][j] * commanded[j];
      speed_sq[i] = thrust * inverse_thrust_coefficient_;
    }
    const auto speed = [&](std::size_t i) {
      out.clamped[i] = speed_sq[i] < min_speed_sq_ || speed_sq[i] > max_speed_sq_;
      return std::sqrt(std::clamp(speed_sq[i], min_speed_sq_, max_speed_sq_));
    };
    // Two rotors a store, as lag_rate() loads them (simd.hpp).
    for (std::size_t i = 0; i < kRotors; i += 2) {
      simd::store(&out.speed[i], simd::Double2{speed(i), speed(i + 1)});
    }
  }

  /// U = M f(omega) with f_i = k_f omega_i^2: what the plant gets.
  [[nodiscard]] MixedInputs applied(const RotorValues& speed) const {
    RotorValues thrust;
    for (std::size_t i = 0; i < kRotors; ++i) thrust[i] = thrust_coefficient_ * speed[i] * speed[i];
    MixedInputs u{};
    for (std::size_t r = 0; r < kRotors; ++r) {
      for (std::size_t j = 0; j < kRotors; ++j) u[r] += mixer_[r][j] * thrust[j];
    }
    return u;
  }

  /// domega_i = (omega_c,i - omega_i) / tau_m (tau_m > 0).
  [[nodiscard]] RotorValues lag_rate(const RotorValues& commanded, const RotorValues& speed) const {
    RotorValues rate;
    for (std::size_t i = 0; i < kRotors; ++i) {
      rate[i] = (commanded[i] - speed[i]) * inverse_time_constant_;
    }
    return rate;
  }

  [[nodiscard]] bool lagged() const { return time_constant_ > 0.0; }

 private:
  using Matrix = std::array<std::array<double, kRotors>, kRotors>;
  Matrix mixer_{};          // M (SPEC §13.2)
  Matrix inverse_mixer_{};  // M^-1
  double thrust_coefficient_;
  double inverse_thrust_coefficient_;
  double min_speed_sq_, max_speed_sq_;
  double time_constant_;
  double inverse_time_constant_;  // 0 without a lag, when lag_rate is not asked for
};

}  // namespace quadsim
