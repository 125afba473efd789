// Time signals for references and disturbances (SPEC §4):
//   s(t) = offset + slope t + sum_k a_k sin(omega_k t + p_k)
// with exact first and second derivatives, which the controller needs (r, dr, ddr).
#pragma once

#include <vector>

namespace quadsim {

struct SineTerm {
  double amplitude = 0.0;  // [signal unit]
  double omega = 0.0;      // [rad/s]; YAML `frequency` [Hz] is converted at load
  double phase = 0.0;      // [rad]
};

/// Value and exact time derivatives of a signal at one instant.
struct SignalValue {
  double value = 0.0;
  double rate = 0.0;          // d/dt
  double acceleration = 0.0;  // d^2/dt^2
};

struct Signal {
  double offset = 0.0;
  double slope = 0.0;  // [signal unit / s]
  std::vector<SineTerm> sines;

  [[nodiscard]] SignalValue evaluate(double t) const;
  [[nodiscard]] double value(double t) const { return evaluate(t).value; }
  [[nodiscard]] bool is_zero() const;
};

}  // namespace quadsim
