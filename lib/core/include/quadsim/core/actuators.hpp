// Rotors (SPEC §13.2): the mixer M from rotor thrusts to (U1, U2, U3, U4), its
// inverse for the commanded inputs, the speed clamp and the first-order motor lag.
// Kept apart from the law that asks for the inputs, as PX4's control allocation is.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

inline constexpr std::size_t kRotors = 4;
/// One value per rotor; T is double or a lane type (simd.hpp).
template <class T>
using RotorValuesOf = std::array<T, kRotors>;
using RotorValues = RotorValuesOf<double>;
/// The four inputs a mixer produces: U1 thrust, U2, U3, U4 torques.
template <class T>
using MixedInputsOf = std::array<T, kRotors>;
using MixedInputs = MixedInputsOf<double>;

/// The rotor speeds the law asks for, and the squares it asked for before the clamp.
template <class T>
struct RotorCommandOf {
  RotorValuesOf<T> speed{};        // omega_c [rad/s]
  RotorValuesOf<T> demanded_sq{};  // f_c / k_f [rad^2/s^2]
};
using RotorCommand = RotorCommandOf<double>;

/// T is double, or a lane type whose lane k is scenario k's rotors (their
/// numbers and geometry each its own), with the same operations in each lane.
template <class T>
class RotorSetOf {
 public:
  RotorSetOf() = default;  // no rotors, or a batch's before gather() fills it
  explicit RotorSetOf(const ActuatorConfig& config)
    requires simd::kScalar<T>;
  /// The lanes of the single-run rotor sets of(0), of(1), ...
  template <class Of>
  static RotorSetOf gather(Of&& of);

  // command(), applied() and lag_rate() run at every right-hand-side evaluation:
  // forced inline, so that the caller keeps its values in registers across them
  // (as a call, applied() cost the sampled loop of configs/beyond/everything.yaml
  // 1 % more instructions, callgrind). They
  // multiply by 1/k_f and 1/tau_m rather than divide: the rotor speeds end a
  // stage's longest chain of dependent operations.

  /// f_c = M^-1 U_c, omega_c,i = sqrt(clamp(f_c,i / k_f, min^2, max^2)).
  [[nodiscard]] RotorCommandOf<T> command(const MixedInputsOf<T>& commanded) const {
    RotorCommandOf<T> out;
    command(commanded, out);
    return out;
  }
  /// The same, written into `out` (where the loop keeps it, so that a later load
  /// of a pair finds both halves stored as one: simd.hpp).
  [[gnu::always_inline]] void command(const MixedInputsOf<T>& commanded,
                                      RotorCommandOf<T>& out) const {
    if constexpr (simd::kScalar<T>) {
      const std::array<simd::Double2, 2> thrust = multiply(inverse_mixer_, commanded);
      for (std::size_t h = 0; h < 2; ++h) {
        const simd::Double2 speed_sq = thrust[h] * inverse_thrust_coefficient_;
        // std::clamp lane by lane (a NaN stays NaN): a max, then a min.
        const simd::Double2 raised = speed_sq < min_speed_sq_pair_ ? min_speed_sq_pair_ : speed_sq;
        const simd::Double2 clamped = raised > max_speed_sq_pair_ ? max_speed_sq_pair_ : raised;
        simd::store(&out.demanded_sq[2 * h], speed_sq);
        simd::store(&out.speed[2 * h],
                    simd::Double2{std::sqrt(clamped[0]), std::sqrt(clamped[1])});
      }
    } else {
      const RotorValuesOf<T> thrust = multiply(inverse_mixer_, commanded);
      for (std::size_t i = 0; i < kRotors; ++i) {
        const T speed_sq = thrust[i] * inverse_thrust_coefficient_;
        // std::clamp's max, then min: raised > max ? max : raised is min_of's.
        const T raised = simd::max_of<T>(speed_sq, min_speed_sq_);
        const T clamped = simd::min_of<T>(raised, max_speed_sq_);
        out.demanded_sq[i] = speed_sq;
        out.speed[i] = simd::sqrt_of(clamped);
      }
    }
  }

  /// Which rotors the limits clamped: f_c / k_f strictly outside [min^2, max^2].
  /// Asked once a sample, for saturated_time, rather than at every stage.
  [[nodiscard]] std::array<simd::MaskOf<T>, kRotors> clamped(
      const RotorCommandOf<T>& command) const {
    std::array<simd::MaskOf<T>, kRotors> out;
    for (std::size_t i = 0; i < kRotors; ++i) {
      if constexpr (simd::kScalar<T>) {
        out[i] = command.demanded_sq[i] < min_speed_sq_ || command.demanded_sq[i] > max_speed_sq_;
      } else {
        out[i] = (command.demanded_sq[i] < min_speed_sq_) | (command.demanded_sq[i] > max_speed_sq_);
      }
    }
    return out;
  }

  /// U = M f(omega) with f_i = k_f omega_i^2: what the plant gets.
  [[nodiscard, gnu::always_inline]] MixedInputsOf<T> applied(const RotorValuesOf<T>& speed) const {
    RotorValuesOf<T> thrust;
    for (std::size_t i = 0; i < kRotors; ++i) thrust[i] = thrust_coefficient_ * speed[i] * speed[i];
    if constexpr (simd::kScalar<T>) {
      const std::array<simd::Double2, 2> u = multiply(mixer_, thrust);
      MixedInputs out;
      simd::store(&out[0], u[0]);
      simd::store(&out[2], u[1]);
      return out;
    } else {
      return multiply(mixer_, thrust);
    }
  }

  /// domega_i = (omega_c,i - omega_i) / tau_m (tau_m > 0).
  [[nodiscard, gnu::always_inline]] RotorValuesOf<T> lag_rate(
      const RotorValuesOf<T>& commanded, const RotorValuesOf<T>& speed) const {
    RotorValuesOf<T> rate;
    for (std::size_t i = 0; i < kRotors; ++i) {
      rate[i] = (commanded[i] - speed[i]) * inverse_time_constant_;
    }
    return rate;
  }

 private:
  template <class>
  friend class RotorSetOf;

  /// A single run's matrix by column, each column as its rows 0-1 and 2-3: two
  /// rows a product. A batch's: by column, a row a lane value.
  using PairedMatrix = std::array<std::array<simd::Double2, 2>, kRotors>;
  using Matrix = std::conditional_t<simd::kScalar<T>, PairedMatrix,
                                    std::array<std::array<T, kRotors>, kRotors>>;
  /// A v, summed over the columns in order as the scalar product would be: rows
  /// 0-1 and 2-3 in a single run, each row in a batch.
  [[gnu::always_inline]] static auto multiply(const Matrix& a, const std::array<T, kRotors>& v) {
    if constexpr (simd::kScalar<T>) {
      std::array<simd::Double2, 2> out;
      for (std::size_t h = 0; h < 2; ++h) {
        out[h] = a[0][h] * v[0] + a[1][h] * v[1] + a[2][h] * v[2] + a[3][h] * v[3];
      }
      return out;
    } else {
      std::array<T, kRotors> out;
      for (std::size_t r = 0; r < kRotors; ++r) {
        out[r] = a[0][r] * v[0] + a[1][r] * v[1] + a[2][r] * v[2] + a[3][r] * v[3];
      }
      return out;
    }
  }

  Matrix mixer_{};          // M (SPEC §13.2)
  Matrix inverse_mixer_{};  // M^-1
  T thrust_coefficient_{};
  T inverse_thrust_coefficient_{};
  T min_speed_sq_{}, max_speed_sq_{};
  simd::Double2 min_speed_sq_pair_{}, max_speed_sq_pair_{};  // a single run's, in both halves
  T inverse_time_constant_{};  // 0 without a lag, when lag_rate is not asked for
};
using RotorSet = RotorSetOf<double>;

template <class T>
template <class Of>
RotorSetOf<T> RotorSetOf<T>::gather(Of&& of) {
  RotorSetOf out;
  const auto lanes = [&](auto member) {
    return simd::gather<T>([&](std::size_t k) { return member(of(k)); });
  };
  for (std::size_t col = 0; col < kRotors; ++col) {
    for (std::size_t row = 0; row < kRotors; ++row) {
      out.mixer_[col][row] =
          lanes([&](const RotorSet& r) { return r.mixer_[col][row / 2][row % 2]; });
      out.inverse_mixer_[col][row] =
          lanes([&](const RotorSet& r) { return r.inverse_mixer_[col][row / 2][row % 2]; });
    }
  }
  out.thrust_coefficient_ = lanes([](const RotorSet& r) { return r.thrust_coefficient_; });
  out.inverse_thrust_coefficient_ =
      lanes([](const RotorSet& r) { return r.inverse_thrust_coefficient_; });
  out.min_speed_sq_ = lanes([](const RotorSet& r) { return r.min_speed_sq_; });
  out.max_speed_sq_ = lanes([](const RotorSet& r) { return r.max_speed_sq_; });
  out.inverse_time_constant_ = lanes([](const RotorSet& r) { return r.inverse_time_constant_; });
  return out;
}

}  // namespace quadsim
