// References and disturbances at the stage times of a fixed-step integrator.
//
// A step of RK4 needs every signal at t_k, t_k + dt/2 and t_k + dt, and t_k + dt is
// the next step's t_k: so each step has two new distinct times. Evaluating sin and
// cos there directly is most of the cost of a step. Instead each sine term keeps
// its phasor (sin, cos of w t_k + p) and turns it by the fixed angles w dt/2 and
// w dt (angle addition: four multiplies). The phasor is re-evaluated directly from
// t_k = k dt every kResyncSteps steps, so rounding cannot accumulate beyond ~100
// ulp: the values agree with Signal::evaluate to ~1e-14 relative, far inside the
// agreement tolerance of SPEC §6.
#pragma once

#include <array>
#include <vector>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/signal.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

class ExogenousSource {
 public:
  static constexpr long long kResyncSteps = 64;

  ExogenousSource(const std::array<Signal, kChannels>& references,
                  const std::array<Signal, kChannels>& disturbances, double dt);

  /// Positions the phasors at t_k = k dt (evaluated directly).
  void seek(long long k);
  /// Moves the phasors from t_k to t_{k+1}; directly every kResyncSteps steps.
  void advance();

  /// The signals at the current t_k.
  void at_step(Exogenous& out) const { evaluate(phasors_, time(), out); }
  /// The signals at t_k + dt/2.
  void at_midpoint(Exogenous& out) const;

  [[nodiscard]] double time() const { return static_cast<double>(step_) * dt_; }

 private:
  struct Term {
    std::size_t signal;  // 0..5 references, 6..11 disturbances
    double amplitude;
    double amplitude_omega;     // a w, for the rate
    double amplitude_omega_sq;  // a w^2, for the acceleration
    double omega, phase;
    double cos_half, sin_half;  // rotation by w dt / 2
    double cos_full, sin_full;  // rotation by w dt
  };
  struct Phasor {
    double sin = 0.0, cos = 1.0;
  };

  void evaluate(const std::vector<Phasor>& phasors, double t, Exogenous& out) const;
  void resync();

  double dt_;
  long long step_ = 0;
  std::array<double, 2 * kChannels> offset_{};
  std::array<double, 2 * kChannels> slope_{};
  std::vector<Term> terms_;
  std::vector<Phasor> phasors_;
  mutable std::vector<Phasor> midpoint_phasors_;  // scratch, sized once
};

}  // namespace quadsim
