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
//
// Spectrum terms (SPEC §12.2) are hundreds of sines per channel at equally
// spaced frequencies w_k = w_lo + (k + 1/2) dw: turning each phasor every step
// would cost more than the rest of the step (at least a multiply and two adds
// per component and time). At the equally spaced times t_0 + j h, h = dt / 2
// (the steps and the midpoints), the sum over k is a chirp-z transform:
//   sum_k C_k e^{i w_k j h} = post_j sum_k (C_k pre_k) kernel_{j - k}
// with C_k = a_k e^{i (w_k t_0 + p_k)} (spectrum_terms.hpp has the tables),
// a convolution done by two FFTs of length L = 2^m >= 2 N for a block of
// (L - N + 1) / 2 steps: about L log2(L) butterflies a block instead of
// 2 N turns a step. Each block starts from C_k evaluated directly at
// t_0 = k dt, so nothing accumulates from one block to the next
// (tests/test_signal.cpp measures the error over 10^6 steps). Steps and gusts
// are evaluated directly, as Signal::evaluate does.
#pragma once

#include <vector>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/signal.hpp"
#include "quadsim/core/sine_terms.hpp"
#include "quadsim/core/spectrum_terms.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

class ExogenousSource {
 public:
  static constexpr long long kResyncSteps = 64;

  /// The scenario's references and disturbances at its dt. Its spectrum terms
  /// must have been realised with its seed (realise_spectra, as the loader does);
  /// std::logic_error otherwise.
  explicit ExogenousSource(const Scenario& scenario);

  /// Positions the phasors at t_k = k dt (evaluated directly).
  void seek(long long k);
  /// Moves the phasors from t_k to t_{k+1}; directly every kResyncSteps steps.
  void advance();

  /// at_midpoint(midpoint), advance() and at_step(next) with one pass over the
  /// sines where no resync falls: the same values.
  void step(Exogenous& midpoint, Exogenous& next);

  /// The signals at the current t_k.
  void at_step(Exogenous& out) const;
  /// The signals at t_k + dt/2.
  void at_midpoint(Exogenous& out) const;

  [[nodiscard]] double time() const { return static_cast<double>(step_) * dt_; }

  // A batch (lockstep.hpp) turns every lane's sines (when they are the same
  // terms) and spectra at once, and asks each lane's source for the rest.
  [[nodiscard]] const SineTermsOf<double>& sines() const { return sines_; }
  [[nodiscard]] const SpectrumTermsOf<double>& spectra() const { return spectra_; }
  /// advance() but for the spectra.
  void advance_sines();
  /// Any step or gust term.
  [[nodiscard]] bool steps_or_gusts() const { return !steps_.empty() || !gusts_.empty(); }
  /// Adds the steps and gusts at t (SPEC §12.2).
  void add_steps_and_gusts(double t, Exogenous& out) const;

 private:
  /// The spectra (at t_k or its midpoint), then the steps and gusts at t, after
  /// the sines: the order Signal::evaluate adds them.
  void add_beyond_sines(bool midpoint, double t, Exogenous& out) const;

  template <class Item>
  struct OnSignal {
    std::size_t signal;
    Item term;
  };

  void add_signal(std::size_t index, const Signal& signal, std::uint64_t seed,
                  std::string_view path);

  double dt_;
  long long step_ = 0;
  SineTermsOf<double> sines_;  // offsets, slopes and sines: all the paper's signals have
  SpectrumTermsOf<double> spectra_;
  std::vector<OnSignal<StepTerm>> steps_;
  std::vector<OnSignal<GustTerm>> gusts_;
  bool beyond_sines_ = false;  // any spectrum, step or gust term
};

}  // namespace quadsim
