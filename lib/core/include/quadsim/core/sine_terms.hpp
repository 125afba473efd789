// The offsets, slopes and sine terms of the twelve signals (SPEC §4), each sine
// by its phasor (exogenous.hpp explains the method). T is double for one
// scenario, or a lane type (simd.hpp) for a batch whose lanes have the same
// terms in the same order (batch_key), each lane its own values.
#pragma once

#include <array>
#include <vector>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

template <class T>
class SineTermsOf {
 public:
  static constexpr std::size_t kSignals = 2 * kChannels;  // 0..5 references, 6..11 disturbances

  struct Term {
    std::size_t signal;
    T amplitude;
    T amplitude_omega;     // a w, for the rate
    T amplitude_omega_sq;  // a w^2, for the acceleration
    T omega, phase;
    T cos_half, sin_half;  // rotation by w dt / 2
    T cos_full, sin_full;  // rotation by w dt
  };
  struct Phasor {
    T sin{};
    T cos = simd::broadcast<T>(1.0);
  };

  void set_line(std::size_t signal, T offset, T slope) {
    offset_[signal] = offset;
    slope_[signal] = slope;
  }
  /// a sin(w t + p) on `signal`, turned by w dt / 2 and w dt at step size dt.
  void add(std::size_t signal, double amplitude, double omega, double phase, double dt)
    requires simd::kScalar<T>
  {
    const SinCos4 turn = sin_cos({0.5 * omega * dt, omega * dt, 0.0, 0.0});
    terms_.push_back({signal, amplitude, amplitude * omega, amplitude * omega * omega, omega,
                      phase, turn.cos[0], turn.sin[0], turn.cos[1], turn.sin[1]});
    phasors_.resize(terms_.size());
    midpoint_phasors_.resize(terms_.size());
  }

  /// The lanes of the terms of(0), of(1), ... (single-run ones, the same terms).
  template <class Of>
  static SineTermsOf gather(Of&& of) {
    SineTermsOf out;
    const auto lanes = [&](auto member) {
      return simd::gather<T>([&](std::size_t k) { return member(of(k)); });
    };
    for (std::size_t i = 0; i < kSignals; ++i) {
      out.offset_[i] = lanes([i](const auto& one) { return one.offset_[i]; });
      out.slope_[i] = lanes([i](const auto& one) { return one.slope_[i]; });
    }
    const std::size_t n = of(0).terms_.size();
    out.terms_.resize(n);
    out.phasors_.resize(n);
    out.midpoint_phasors_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      Term& term = out.terms_[j];
      const auto field = [&](auto member) {
        return lanes([&](const auto& one) { return member(one.terms_[j]); });
      };
      term.signal = of(0).terms_[j].signal;
      term.amplitude = field([](const auto& t) { return t.amplitude; });
      term.amplitude_omega = field([](const auto& t) { return t.amplitude_omega; });
      term.amplitude_omega_sq = field([](const auto& t) { return t.amplitude_omega_sq; });
      term.omega = field([](const auto& t) { return t.omega; });
      term.phase = field([](const auto& t) { return t.phase; });
      term.cos_half = field([](const auto& t) { return t.cos_half; });
      term.sin_half = field([](const auto& t) { return t.sin_half; });
      term.cos_full = field([](const auto& t) { return t.cos_full; });
      term.sin_full = field([](const auto& t) { return t.sin_full; });
      out.phasors_[j] = {lanes([&](const auto& one) { return one.phasors_[j].sin; }),
                         lanes([&](const auto& one) { return one.phasors_[j].cos; })};
    }
    return out;
  }

  /// The signals' term sequence: signal of term j, for every j.
  [[nodiscard]] std::size_t size() const { return terms_.size(); }
  [[nodiscard]] std::size_t signal_of(std::size_t j) const { return terms_[j].signal; }

  /// The phasors directly at t.
  void resync(double t) {
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      const auto turned = sin_cos(terms_[j].omega * t + terms_[j].phase);
      phasors_[j] = {turned.sin, turned.cos};
    }
  }
  /// The phasors from t_k to t_{k+1}:
  /// sin(a + h) = sin a cos h + cos a sin h; cos(a + h) = cos a cos h - sin a sin h.
  void advance() {
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      const Term& term = terms_[j];
      const Phasor p = phasors_[j];
      phasors_[j] = {p.sin * term.cos_full + p.cos * term.sin_full,
                     p.cos * term.cos_full - p.sin * term.sin_full};
    }
  }

  /// The signals at t_k (the phasors' time t), or at its midpoint t.
  void at(bool midpoint, double t, ExogenousOf<T>& out) const {
    if (!midpoint) {
      evaluate(phasors_, t, out);
      return;
    }
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      const Term& term = terms_[j];
      const Phasor p = phasors_[j];
      midpoint_phasors_[j] = {p.sin * term.cos_half + p.cos * term.sin_half,
                              p.cos * term.cos_half - p.sin * term.sin_half};
    }
    evaluate(midpoint_phasors_, t, out);
  }

 private:
  template <class>
  friend class SineTermsOf;

  // s = offset + slope t + sum a sin; ds = slope + sum a w cos; dds = -sum a w^2 sin
  void evaluate(const std::vector<Phasor>& phasors, double t, ExogenousOf<T>& out) const {
    for (std::size_t i = 0; i < kChannels; ++i) {
      out.reference[i] = offset_[i] + slope_[i] * t;
      out.reference_rate[i] = slope_[i];
      out.reference_acceleration[i] = T{};
      out.disturbance[i] = offset_[kChannels + i] + slope_[kChannels + i] * t;
    }
    for (std::size_t j = 0; j < terms_.size(); ++j) {
      const Term& term = terms_[j];
      const Phasor& p = phasors[j];
      if (term.signal < kChannels) {
        out.reference[term.signal] += term.amplitude * p.sin;
        out.reference_rate[term.signal] += term.amplitude_omega * p.cos;
        out.reference_acceleration[term.signal] -= term.amplitude_omega_sq * p.sin;
      } else {
        out.disturbance[term.signal - kChannels] += term.amplitude * p.sin;
      }
    }
  }

  std::array<T, kSignals> offset_{};
  std::array<T, kSignals> slope_{};
  std::vector<Term> terms_;
  std::vector<Phasor> phasors_;
  mutable std::vector<Phasor> midpoint_phasors_;  // scratch, sized once
};

}  // namespace quadsim
