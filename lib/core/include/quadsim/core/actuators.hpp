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

/// The rotor speeds the law asks for, and the squares it asked for before the clamp.
struct RotorCommand {
  RotorValues speed{};         // omega_c [rad/s]
  RotorValues demanded_sq{};   // f_c / k_f [rad^2/s^2]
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
  /// The same, written into `out` (where the loop keeps it, so that a later load
  /// of a pair finds both halves stored as one: simd.hpp).
  void command(const MixedInputs& commanded, RotorCommand& out) const {
    const std::array<simd::Double2, 2> thrust = multiply(inverse_mixer_pairs_, commanded);
    for (std::size_t h = 0; h < 2; ++h) {
      const simd::Double2 speed_sq = thrust[h] * inverse_thrust_coefficient_;
      // std::clamp lane by lane (a NaN stays NaN): a max, then a min.
      const simd::Double2 raised = speed_sq < min_speed_sq_pair_ ? min_speed_sq_pair_ : speed_sq;
      const simd::Double2 clamped = raised > max_speed_sq_pair_ ? max_speed_sq_pair_ : raised;
      simd::store(&out.demanded_sq[2 * h], speed_sq);
      simd::store(&out.speed[2 * h],
                  simd::Double2{std::sqrt(clamped[0]), std::sqrt(clamped[1])});
    }
  }

  /// Which rotors the limits clamped: f_c / k_f strictly outside [min^2, max^2].
  /// Asked once a sample, for saturated_time, rather than at every stage.
  [[nodiscard]] std::array<bool, kRotors> clamped(const RotorCommand& command) const {
    std::array<bool, kRotors> out;
    for (std::size_t i = 0; i < kRotors; ++i) {
      out[i] = command.demanded_sq[i] < min_speed_sq_ || command.demanded_sq[i] > max_speed_sq_;
    }
    return out;
  }

  /// U = M f(omega) with f_i = k_f omega_i^2: what the plant gets.
  [[nodiscard]] MixedInputs applied(const RotorValues& speed) const {
    RotorValues thrust;
    for (std::size_t i = 0; i < kRotors; ++i) thrust[i] = thrust_coefficient_ * speed[i] * speed[i];
    const std::array<simd::Double2, 2> u = multiply(mixer_pairs_, thrust);
    MixedInputs out;
    simd::store(&out[0], u[0]);
    simd::store(&out[2], u[1]);
    return out;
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
  /// A matrix by column, each column as its rows 0-1 and 2-3: two rows a product.
  using PairedMatrix = std::array<std::array<simd::Double2, 2>, kRotors>;
  /// A v, rows 0-1 and 2-3, summed over the columns in order as the scalar
  /// product would be.
  [[gnu::always_inline]] static std::array<simd::Double2, 2> multiply(
      const PairedMatrix& a, const std::array<double, kRotors>& v) {
    std::array<simd::Double2, 2> out;
    for (std::size_t h = 0; h < 2; ++h) {
      out[h] = a[0][h] * v[0] + a[1][h] * v[1] + a[2][h] * v[2] + a[3][h] * v[3];
    }
    return out;
  }

  PairedMatrix mixer_pairs_{};          // M (SPEC §13.2)
  PairedMatrix inverse_mixer_pairs_{};  // M^-1
  double thrust_coefficient_;
  double inverse_thrust_coefficient_;
  double min_speed_sq_, max_speed_sq_;
  simd::Double2 min_speed_sq_pair_, max_speed_sq_pair_;  // the same in both lanes
  double time_constant_;
  double inverse_time_constant_;  // 0 without a lag, when lag_rate is not asked for
};

}  // namespace quadsim
