// The offsets, slopes and sine terms of the twelve signals (SPEC §4), each sine
// by its phasor (exogenous.hpp explains the method). T is double for one
// scenario, or a lane type (simd.hpp) for a batch whose lanes have the same
// terms in the same order (batch_key), each lane its own values.
#pragma once

#include <array>
#include <cstddef>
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
  // a step walk one array a kind.
  struct Term {
    T sin{};
    T cos = simd::broadcast<T>(1.0);
    T amplitude{};
    T amplitude_omega{};       // a w, for a reference's rate
    T amplitude_omega_sq{};    // a w^2, for a reference's acceleration
    T cos_half{}, sin_half{};  // rotation by w dt / 2
    T cos_full{}, sin_full{};  // rotation by w dt
    T omega{}, phase{};
    std::size_t channel = 0;   // of its kind: reference or disturbance i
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
    const std::size_t channel = signal % kChannels;
    term.channel = channel;
    // After the channel's earlier terms: each channel's terms lie together.
    const bool reference = signal < kChannels;
    std::vector<Term>& terms = reference ? references_ : disturbances_;
    std::array<std::size_t, kChannels + 1>& begin =
        reference ? reference_begin_ : disturbance_begin_;
    terms.insert(terms.begin() + static_cast<std::ptrdiff_t>(begin[channel + 1]), term);
    for (std::size_t i = channel + 1; i <= kChannels; ++i) ++begin[i];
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
    const auto gather_kind = [&](auto kind, std::vector<Term>& terms) {
      terms.resize(kind(of(0)).size());
      for (std::size_t j = 0; j < terms.size(); ++j) {
        const auto field = [&](auto member) {
          return lanes([&](const auto& one) { return member(kind(one)[j]); });
        };
        Term& term = terms[j];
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
        term.channel = kind(of(0))[j].channel;
      }
    };
    gather_kind([](const auto& one) -> const auto& { return one.references_; }, out.references_);
    gather_kind([](const auto& one) -> const auto& { return one.disturbances_; },
                out.disturbances_);
    out.reference_begin_ = of(0).reference_begin_;
    out.disturbance_begin_ = of(0).disturbance_begin_;
    return out;
  }

  /// The terms as stored, the references' then the disturbances' (each channel's
  /// together, in the order added): the signal of term j, for every j.
  [[nodiscard]] std::size_t size() const { return references_.size() + disturbances_.size(); }
  [[nodiscard]] std::size_t signal_of(std::size_t j) const {
    if (j < references_.size()) return references_[j].channel;
    return kChannels + disturbances_[j - references_.size()].channel;
  }

  /// The phasors directly at t.
  void resync(double t) {
    for (std::vector<Term>* terms : {&references_, &disturbances_}) {
      for (Term& term : *terms) {
        const auto turned = sin_cos(term.omega * t + term.phase);
        term.sin = turned.sin;
        term.cos = turned.cos;
      }
    }
  }
  /// The phasors from t_k to t_{k+1}:
  /// sin(a + h) = sin a cos h + cos a sin h; cos(a + h) = cos a cos h - sin a sin h.
  void advance() {
    for (std::vector<Term>* terms : {&references_, &disturbances_}) {
      for (Term& term : *terms) {
        const Phasor turned = advanced(term);
        term.sin = turned.sin;
        term.cos = turned.cos;
      }
    }
  }

  /// at(true, t_mid, mid), advance() and at(false, t_next, next) in one pass over
  /// the terms: each phasor is read once and turned by w dt / 2 and by w dt in
  /// registers, each value computed with the operations of those three, in
  /// their order. A batch goes channel by channel, each signal's sums in
  /// registers and stored once, not added into `mid` and `next` in memory term
  /// by term: case 3's 8-lane step about 8 ns (2 %) faster; a single run keeps
  /// the one loop over the terms, whose twelve loops a channel cost it 111
  /// instructions a step (callgrind). A channel's terms start at the end of
  /// the channel's before: one address a channel to compute, not two (case 3's
  /// 4-lane step 40 instructions fewer, callgrind). That end, not the loop's
  /// pointer after the loop, which GCC computed anew with a multiplication (64
  /// instructions more).
  void step(double t_mid, double t_next, ExogenousOf<T>& mid, ExogenousOf<T>& next) {
    if constexpr (simd::kScalar<T>) {
      lines(t_mid, mid);
      lines(t_next, next);
      for (Term& term : references_) turn_reference(term, mid, next);
      for (Term& term : disturbances_) {
        turn_disturbance(term, mid.disturbance[term.channel], next.disturbance[term.channel]);
      }
    } else {
      Term* reference = references_.data();
      Term* disturbance = disturbances_.data();
#pragma GCC unroll 6
      for (std::size_t i = 0; i < kChannels; ++i) {
        Reference at_mid = line(i, t_mid), at_next = line(i, t_next);
        Term* const references_end = references_.data() + reference_begin_[i + 1];
        for (Term* term = reference; term != references_end; ++term) {
          turn_reference(*term, at_mid, at_next);
        }
        reference = references_end;
        store(i, at_mid, mid);
        store(i, at_next, next);
        T disturbance_mid = disturbance_line(i, t_mid);
        T disturbance_next = disturbance_line(i, t_next);
        Term* const disturbances_end = disturbances_.data() + disturbance_begin_[i + 1];
        for (Term* term = disturbance; term != disturbances_end; ++term) {
          turn_disturbance(*term, disturbance_mid, disturbance_next);
        }
        disturbance = disturbances_end;
        mid.disturbance[i] = disturbance_mid;
        next.disturbance[i] = disturbance_next;
      }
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

  struct Phasor {
    T sin, cos;
  };
  /// The term's phasor turned by w dt.
  [[gnu::always_inline]] static Phasor advanced(const Term& term) {
    return {term.sin * term.cos_full + term.cos * term.sin_full,
            term.cos * term.cos_full - term.sin * term.sin_full};
  }
  /// The term's phasor turned by w dt / 2, the midpoint's.
  [[gnu::always_inline]] static Phasor halved(const Term& term) {
    return {term.sin * term.cos_half + term.cos * term.sin_half,
            term.cos * term.cos_half - term.sin * term.sin_half};
  }
  /// A reference's value, rate and acceleration, summed in registers.
  struct Reference {
    T value, rate, acceleration;
  };
  /// Reference i's offset and slope at t.
  [[gnu::always_inline]] Reference line(std::size_t i, double t) const {
    return {offset_[i] + slope_[i] * t, slope_[i], T{}};
  }
  /// Disturbance i's offset and slope at t.
  [[gnu::always_inline]] T disturbance_line(std::size_t i, double t) const {
    return offset_[kChannels + i] + slope_[kChannels + i] * t;
  }
  [[gnu::always_inline]] static void store(std::size_t i, const Reference& reference,
                                           ExogenousOf<T>& out) {
    out.reference[i] = reference.value;
    out.reference_rate[i] = reference.rate;
    out.reference_acceleration[i] = reference.acceleration;
  }
  /// step()'s turn of a reference term: its values at the midpoint into `mid`
  /// and at t_{k+1} into `next` (a Reference or the signals), its phasor turned.
  template <class Out>
  [[gnu::always_inline]] static void turn_reference(Term& term, Out& mid, Out& next) {
    const Term one = term;  // out's stores cannot alias it
    const Phasor halfway = halved(one);
    const Phasor turned = advanced(one);
    add_reference(one, halfway.sin, halfway.cos, mid);
    add_reference(one, turned.sin, turned.cos, next);
    term.sin = turned.sin;
    term.cos = turned.cos;
  }
  /// The same for a disturbance term, its sine only.
  [[gnu::always_inline]] static void turn_disturbance(Term& term, T& mid, T& next) {
    const Term one = term;
    const Phasor turned = advanced(one);
    mid += one.amplitude * halved(one).sin;
    next += one.amplitude * turned.sin;
    term.sin = turned.sin;
    term.cos = turned.cos;
  }
  /// The offsets and slopes at t.
  [[gnu::always_inline]] void lines(double t, ExogenousOf<T>& out) const {
#pragma GCC unroll 6
    for (std::size_t i = 0; i < kChannels; ++i) {
      store(i, line(i, t), out);
      out.disturbance[i] = disturbance_line(i, t);
    }
  }
  /// A reference term's value, rate and acceleration from its phasor (sin, cos).
  [[gnu::always_inline]] static void add_reference(const Term& term, T sin, T cos, T& value,
                                                   T& rate, T& acceleration) {
    value += term.amplitude * sin;
    rate += term.amplitude_omega * cos;
    acceleration -= term.amplitude_omega_sq * sin;
  }
  [[gnu::always_inline]] static void add_reference(const Term& term, T sin, T cos,
                                                   Reference& out) {
    add_reference(term, sin, cos, out.value, out.rate, out.acceleration);
  }
  [[gnu::always_inline]] static void add_reference(const Term& term, T sin, T cos,
                                                   ExogenousOf<T>& out) {
    add_reference(term, sin, cos, out.reference[term.channel], out.reference_rate[term.channel],
                  out.reference_acceleration[term.channel]);
  }

  // s = offset + slope t + sum a sin; ds = slope + sum a w cos; dds = -sum a w^2 sin,
  // each signal's sums in its terms' order: the references' terms, then the
  // disturbances', no branch on the kind. The midpoint turns each phasor by
  // w dt / 2 as advance() turns it by w dt, in registers, and a disturbance's
  // sine only.
  template <bool kMidpoint>
  void evaluate(double t, ExogenousOf<T>& out) const {
    const auto phasor = [](const Term& term) -> Phasor {
      if constexpr (kMidpoint) {
        return halved(term);
      } else {
        return {term.sin, term.cos};
      }
    };
    lines(t, out);
    for (const Term& term : references_) {
      const Phasor at = phasor(term);
      add_reference(term, at.sin, at.cos, out);
    }
    for (const Term& term : disturbances_) {
      out.disturbance[term.channel] += term.amplitude * phasor(term).sin;
    }
  }

  std::array<T, kSignals> offset_{};
  std::array<T, kSignals> slope_{};
  std::vector<Term> references_;    // channel i's: [reference_begin_[i], reference_begin_[i + 1])
  std::vector<Term> disturbances_;  // the same with disturbance_begin_
  std::array<std::size_t, kChannels + 1> reference_begin_{}, disturbance_begin_{};
};

}  // namespace quadsim
