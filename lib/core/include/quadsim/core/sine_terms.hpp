// The offsets, slopes and sine terms of the twelve signals (SPEC §4), each sine
// by its phasor (exogenous.hpp explains the method). T is double for one
// scenario, or a lane type (simd.hpp) for a batch whose lanes have the same
// terms in the same order (batch_key), each lane its own values.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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

  // A term's phasor (sin, cos of w t_k + p) beside its constants: the passes of
  // a step walk one array.
  struct Term {
    T sin{};
    T cos = simd::broadcast<T>(1.0);
    T amplitude{};
    T amplitude_omega{};     // a w, for the rate
    T amplitude_omega_sq{};  // a w^2, for the acceleration
    T cos_half{}, sin_half{};  // rotation by w dt / 2
    T cos_full{}, sin_full{};  // rotation by w dt
    T omega{}, phase{};
  };

  void set_line(std::size_t signal, T offset, T slope) {
    offset_[signal] = offset;
    slope_[signal] = slope;
  }
  /// a sin(w t + p) on `signal`, after its earlier terms, turned by w dt / 2 and
  /// w dt at step size dt. Its phasor is set by the next resync.
  void add(std::size_t signal, double amplitude, double omega, double phase, double dt)
    requires simd::kScalar<T>
  {
    const SinCos4 turn = sin_cos({0.5 * omega * dt, omega * dt, 0.0, 0.0});
    Term term;
    term.amplitude = amplitude;
    term.amplitude_omega = amplitude * omega;
    term.amplitude_omega_sq = amplitude * omega * omega;
    term.cos_half = turn.cos[0];
    term.sin_half = turn.sin[0];
    term.cos_full = turn.cos[1];
    term.sin_full = turn.sin[1];
    term.omega = omega;
    term.phase = phase;
    std::ptrdiff_t at = 0;
    for (std::size_t i = 0; i <= signal; ++i) at += count_[i];
    terms_.insert(terms_.begin() + at, term);
    ++count_[signal];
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
    out.count_ = of(0).count_;
    out.terms_.resize(of(0).terms_.size());
    for (std::size_t j = 0; j < out.terms_.size(); ++j) {
      Term& term = out.terms_[j];
      const auto field = [&](auto member) {
        return lanes([&](const auto& one) { return member(one.terms_[j]); });
      };
      term.sin = field([](const auto& t) { return t.sin; });
      term.cos = field([](const auto& t) { return t.cos; });
      term.amplitude = field([](const auto& t) { return t.amplitude; });
      term.amplitude_omega = field([](const auto& t) { return t.amplitude_omega; });
      term.amplitude_omega_sq = field([](const auto& t) { return t.amplitude_omega_sq; });
      term.cos_half = field([](const auto& t) { return t.cos_half; });
      term.sin_half = field([](const auto& t) { return t.sin_half; });
      term.cos_full = field([](const auto& t) { return t.cos_full; });
      term.sin_full = field([](const auto& t) { return t.sin_full; });
      term.omega = field([](const auto& t) { return t.omega; });
      term.phase = field([](const auto& t) { return t.phase; });
    }
    return out;
  }

  /// The terms as stored, signal by signal (each signal's in the order added):
  /// the signal of term j, for every j.
  [[nodiscard]] std::size_t size() const { return terms_.size(); }
  [[nodiscard]] std::size_t signal_of(std::size_t j) const {
    std::size_t i = 0;
    for (std::size_t end = count_[0]; end <= j; end += count_[i]) ++i;
    return i;
  }

  /// The phasors directly at t.
  void resync(double t) {
    for (Term& term : terms_) {
      const auto turned = sin_cos(term.omega * t + term.phase);
      term.sin = turned.sin;
      term.cos = turned.cos;
    }
  }
  /// The phasors from t_k to t_{k+1}:
  /// sin(a + h) = sin a cos h + cos a sin h; cos(a + h) = cos a cos h - sin a sin h.
  void advance() {
    for (Term& term : terms_) {
      const T sin = term.sin;
      term.sin = sin * term.cos_full + term.cos * term.sin_full;
      term.cos = term.cos * term.cos_full - sin * term.sin_full;
    }
  }

  /// The signals at t_k (the phasors' time t), or at its midpoint t.
  void at(bool midpoint, double t, ExogenousOf<T>& out) const {
    if (midpoint) {
      evaluate<true>(t, out);
    } else {
      evaluate<false>(t, out);
    }
  }

 private:
  template <class>
  friend class SineTermsOf;

  // s = offset + slope t + sum a sin; ds = slope + sum a w cos; dds = -sum a w^2 sin,
  // each signal's sums in its terms' order. The midpoint turns each phasor by
  // w dt / 2 as advance() turns it by w dt, in registers, and a disturbance's
  // sine only.
  template <bool kMidpoint>
  void evaluate(double t, ExogenousOf<T>& out) const {
    const auto sin_of = [](const Term& term) {
      if constexpr (kMidpoint) {
        return term.sin * term.cos_half + term.cos * term.sin_half;
      } else {
        return term.sin;
      }
    };
    const auto cos_of = [](const Term& term) {
      if constexpr (kMidpoint) {
        return term.cos * term.cos_half - term.sin * term.sin_half;
      } else {
        return term.cos;
      }
    };
    const Term* term = terms_.data();
#pragma GCC unroll 6
    for (std::size_t i = 0; i < kChannels; ++i) {
      T value = offset_[i] + slope_[i] * t;
      T rate = slope_[i];
      T acceleration{};
      for (std::uint32_t n = count_[i]; n != 0; --n, ++term) {
        const T sin = sin_of(*term);
        value += term->amplitude * sin;
        rate += term->amplitude_omega * cos_of(*term);
        acceleration -= term->amplitude_omega_sq * sin;
      }
      out.reference[i] = value;
      out.reference_rate[i] = rate;
      out.reference_acceleration[i] = acceleration;
    }
#pragma GCC unroll 6
    for (std::size_t i = kChannels; i < kSignals; ++i) {
      T value = offset_[i] + slope_[i] * t;
      for (std::uint32_t n = count_[i]; n != 0; --n, ++term) {
        value += term->amplitude * sin_of(*term);
      }
      out.disturbance[i - kChannels] = value;
    }
  }

  std::array<T, kSignals> offset_{};
  std::array<T, kSignals> slope_{};
  std::array<std::uint32_t, kSignals> count_{};  // terms per signal
  std::vector<Term> terms_;                     // signal by signal
};

}  // namespace quadsim
