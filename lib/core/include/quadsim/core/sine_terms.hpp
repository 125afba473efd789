// The offsets, slopes and sine terms of the twelve signals (SPEC §4), each sine
// by its phasor (exogenous.hpp explains the method). T is double for one
// scenario, or a lane type (simd.hpp) for a batch whose lanes have the same
// terms in the same order (batch_key), each lane its own values.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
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

    /// Every number of a term, for the passes that gather, pack or compare
    /// them all: one list, so that none is left out of one of them.
    static constexpr auto numbers() {
      return std::array{&Term::sin,      &Term::cos,      &Term::amplitude,
                        &Term::amplitude_omega,           &Term::amplitude_omega_sq,
                        &Term::cos_half, &Term::sin_half, &Term::cos_full,
                        &Term::sin_full, &Term::omega,    &Term::phase};
    }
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
        constexpr auto lanes_numbers = Term::numbers();
        constexpr auto one_numbers = SineTermsOf<double>::Term::numbers();
        for (std::size_t n = 0; n < lanes_numbers.size(); ++n) {
          term.*lanes_numbers[n] = field([&](const auto& t) { return t.*one_numbers[n]; });
        }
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

  /// Whether `other` has these terms with these values, bit for bit (its
  /// phasors included): a batch whose lanes all do packs the terms instead.
  [[nodiscard]] bool same_values(const SineTermsOf& other) const
    requires simd::kScalar<T>
  {
    const auto same = [](double a, double b) {
      return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
    };
    const auto same_terms = [&](const std::vector<Term>& a, const std::vector<Term>& b) {
      if (a.size() != b.size()) return false;
      for (std::size_t j = 0; j < a.size(); ++j) {
        const Term &x = a[j], &y = b[j];
        if (x.channel != y.channel) return false;
        for (double Term::*number : Term::numbers()) {
          if (!same(x.*number, y.*number)) return false;
        }
      }
      return true;
    };
    for (std::size_t i = 0; i < kSignals; ++i) {
      if (!same(offset_[i], other.offset_[i]) || !same(slope_[i], other.slope_[i])) return false;
    }
    return same_terms(references_, other.references_) &&
           same_terms(disturbances_, other.disturbances_);
  }

  /// The phasors directly at t.
  void resync(double t) {
    resync_terms(references_, t);
    resync_terms(disturbances_, t);
  }
  /// The phasors from t_k to t_{k+1}:
  /// sin(a + h) = sin a cos h + cos a sin h; cos(a + h) = cos a cos h - sin a sin h.
  void advance() {
    advance_terms(references_);
    advance_terms(disturbances_);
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
  template <class>
  friend class PackedSinesOf;

  struct Phasor {
    T sin, cos;
  };
  /// resync() and advance() of `terms` (PackedSinesOf's packs too).
  static void resync_terms(std::vector<Term>& terms, double t) {
    for (Term& term : terms) {
      const auto turned = sin_cos(term.omega * t + term.phase);
      term.sin = turned.sin;
      term.cos = turned.cos;
    }
  }
  static void advance_terms(std::vector<Term>& terms) {
    for (Term& term : terms) {
      const Phasor turned = advanced(term);
      term.sin = turned.sin;
      term.cos = turned.cos;
    }
  }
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

/// One scenario's signals as PackedSinesOf computes them: each kind's six
/// channels in the first lanes of its rows.
template <std::size_t kPadded>
struct PackedSignals {
  std::array<double, kPadded> reference{};
  std::array<double, kPadded> reference_rate{};
  std::array<double, kPadded> reference_acceleration{};
  std::array<double, kPadded> disturbance{};
};

/// The sine terms of a batch whose lanes all have the same ones, values and
/// all (a grid over gains leaves the signals alike): the channels, not the
/// lanes, side by side in V's lanes. Slot m of a kind holds each channel's
/// m-th term of that kind, so that a signal's sums are SineTermsOf's, from its
/// line, in its terms' order, with the channels' in the same operations: one
/// scenario's signals, every lane's (docs/performance.md, "Signals alike in
/// every lane"). A channel with fewer terms gets terms that add exactly
/// nothing: amplitude -0 and a w -0 (x + -0 is x), a w^2 +0 (x - +0 is x),
/// phasor (sin, cos) = (+0, 1) whatever its turns (w = 0, phase 0).
template <class V>
class PackedSinesOf {
 public:
  static constexpr std::size_t kWidth = simd::kLaneCount<V>;
  static constexpr std::size_t kRows = (kChannels + kWidth - 1) / kWidth;  // packs a slot
  static constexpr std::size_t kPadded = kRows * kWidth;
  using Signals = PackedSignals<kPadded>;

  explicit PackedSinesOf(const SineTermsOf<double>& one) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      simd::set_lane(reference_offset_[i / kWidth], i % kWidth, one.offset_[i]);
      simd::set_lane(reference_slope_[i / kWidth], i % kWidth, one.slope_[i]);
      simd::set_lane(disturbance_offset_[i / kWidth], i % kWidth, one.offset_[kChannels + i]);
      simd::set_lane(disturbance_slope_[i / kWidth], i % kWidth, one.slope_[kChannels + i]);
    }
    pack(one.references_, one.reference_begin_, references_, reference_slots_);
    pack(one.disturbances_, one.disturbance_begin_, disturbances_, disturbance_slots_);
  }

  /// The phasors directly at t, as SineTermsOf::resync.
  void resync(double t) {
    Terms::resync_terms(references_, t);
    Terms::resync_terms(disturbances_, t);
  }
  /// The phasors from t_k to t_{k+1}, as SineTermsOf::advance.
  void advance() {
    Terms::advance_terms(references_);
    Terms::advance_terms(disturbances_);
  }
  /// The signals at t_k (the phasors' time t), or at its midpoint t, as SineTermsOf::at.
  void at(bool midpoint, double t, Signals& out) const {
    for (std::size_t r = 0; r < kRows; ++r) {
      Reference reference = line(r, t);
      for (std::size_t m = 0; m < reference_slots_; ++m) {
        const Pack& pack = references_[m * kRows + r];
        const Phasor at = midpoint ? Terms::halved(pack) : Phasor{pack.sin, pack.cos};
        Terms::add_reference(pack, at.sin, at.cos, reference);
      }
      store(r, reference, out);
      V disturbance = disturbance_line(r, t);
      for (std::size_t m = 0; m < disturbance_slots_; ++m) {
        const Pack& pack = disturbances_[m * kRows + r];
        disturbance += pack.amplitude * (midpoint ? Terms::halved(pack).sin : pack.sin);
      }
      simd::store_lanes(&out.disturbance[r * kWidth], disturbance);
    }
  }
  /// at(true, t_mid, mid), advance() and at(false, t_next, next), as
  /// SineTermsOf::step: its turns of a term, on a pack.
  void step(double t_mid, double t_next, Signals& mid, Signals& next) {
    for (std::size_t r = 0; r < kRows; ++r) {
      Reference at_mid = line(r, t_mid), at_next = line(r, t_next);
      for (std::size_t m = 0; m < reference_slots_; ++m) {
        Terms::turn_reference(references_[m * kRows + r], at_mid, at_next);
      }
      store(r, at_mid, mid);
      store(r, at_next, next);
      V disturbance_mid = disturbance_line(r, t_mid), disturbance_next = disturbance_line(r, t_next);
      for (std::size_t m = 0; m < disturbance_slots_; ++m) {
        Terms::turn_disturbance(disturbances_[m * kRows + r], disturbance_mid, disturbance_next);
      }
      simd::store_lanes(&mid.disturbance[r * kWidth], disturbance_mid);
      simd::store_lanes(&next.disturbance[r * kWidth], disturbance_next);
    }
  }

 private:
  // A pack is SineTermsOf's term over V, its lanes channels (`channel` unused).
  using Terms = SineTermsOf<V>;
  using Pack = typename Terms::Term;
  using Phasor = typename Terms::Phasor;
  using Reference = typename Terms::Reference;

  /// Slot m of channel i: the channel's m-th term, pack m kRows + i / W, lane i % W.
  static void pack(const std::vector<SineTermsOf<double>::Term>& terms,
                   const std::array<std::size_t, kChannels + 1>& begin, std::vector<Pack>& packs,
                   std::size_t& slots) {
    Pack nothing;  // adds nothing, whatever its turns (the class comment)
    nothing.sin = V{};
    nothing.cos = simd::broadcast<V>(1.0);
    nothing.amplitude = nothing.amplitude_omega = simd::broadcast<V>(-0.0);
    nothing.amplitude_omega_sq = nothing.sin_half = nothing.sin_full = V{};
    nothing.cos_half = nothing.cos_full = simd::broadcast<V>(1.0);
    nothing.omega = nothing.phase = V{};
    slots = 0;
    for (std::size_t i = 0; i < kChannels; ++i) slots = std::max(slots, begin[i + 1] - begin[i]);
    packs.assign(slots * kRows, nothing);
    for (std::size_t i = 0; i < kChannels; ++i) {
      for (std::size_t m = 0; m < begin[i + 1] - begin[i]; ++m) {
        const SineTermsOf<double>::Term& term = terms[begin[i] + m];
        Pack& pack = packs[m * kRows + i / kWidth];
        const std::size_t k = i % kWidth;
        constexpr auto pack_numbers = Pack::numbers();
        constexpr auto term_numbers = SineTermsOf<double>::Term::numbers();
        for (std::size_t n = 0; n < pack_numbers.size(); ++n) {
          simd::set_lane(pack.*pack_numbers[n], k, term.*term_numbers[n]);
        }
      }
    }
  }
  [[gnu::always_inline]] Reference line(std::size_t r, double t) const {
    return {reference_offset_[r] + reference_slope_[r] * t, reference_slope_[r], V{}};
  }
  [[gnu::always_inline]] V disturbance_line(std::size_t r, double t) const {
    return disturbance_offset_[r] + disturbance_slope_[r] * t;
  }
  [[gnu::always_inline]] static void store(std::size_t r, const Reference& reference,
                                           Signals& out) {
    simd::store_lanes(&out.reference[r * kWidth], reference.value);
    simd::store_lanes(&out.reference_rate[r * kWidth], reference.rate);
    simd::store_lanes(&out.reference_acceleration[r * kWidth], reference.acceleration);
  }

  std::array<V, kRows> reference_offset_{}, reference_slope_{};
  std::array<V, kRows> disturbance_offset_{}, disturbance_slope_{};
  std::vector<Pack> references_, disturbances_;  // slot m, row r: m kRows + r
  std::size_t reference_slots_ = 0, disturbance_slots_ = 0;
};

}  // namespace quadsim
