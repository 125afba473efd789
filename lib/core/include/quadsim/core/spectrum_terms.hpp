// The spectrum terms of the twelve signals (SPEC §12.2), each component by its
// phasor a (sin, cos)(w t + p) (exogenous.hpp explains the method: blocks of
// kBlockSteps turns into a cache of sums, the midpoint from weighted sums, a
// direct evaluation every kResyncSteps steps). T is double for one scenario, or
// a lane type (simd.hpp) for a batch: its components are the same in number
// and order in every lane (batch_key has each signal's component counts), each
// lane its own realisation, so its own amplitudes, phases, frequencies and
// rotations.
//
// The sums of a disturbance go to kPartials partial sums per turn, component i
// into partial i mod kPartials in index order, reduced in one fixed tree. One
// scenario vectorises over the components: a unit of four components, the
// partials the elements of two vectors. A batch vectorises over the lanes: a
// unit of one component, kPartials vectors of partials. Both run turn_and_sum,
// so each lane of a batch adds the same numbers in the same order as its single
// run: the lanes of a batch compute per lane what the single run computes, and
// gain by doing it for eight scenarios in one AVX-512 instruction.
#pragma once

#include <array>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

namespace spectrum_kernel {

inline constexpr std::size_t kPartials = 8;
inline constexpr std::size_t kTurns = 64;  // SpectrumTermsOf::kBlockSteps

// Units never cross a call (load and store are always inlined), so GCC's note
// that a vector's calling convention differs between instruction sets does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

template <class V>
[[gnu::always_inline]] inline V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
[[gnu::always_inline]] inline void store(double* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}

/// ((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7)): kPartials = R W elements
/// of R vectors of W doubles, or R = kPartials vectors.
template <class V, std::size_t R>
[[gnu::always_inline]] inline auto fold(const std::array<V, R>& p) {
  constexpr std::size_t kWidth = kPartials / R;
  static_assert(R == kPartials || kWidth == simd::kLaneCount<V>);
  const auto at = [&p](std::size_t m) {
    if constexpr (R == kPartials) {
      return p[m];
    } else {
      return p[m / kWidth][m % kWidth];
    }
  };
  return ((at(0) + at(1)) + (at(2) + at(3))) + ((at(4) + at(5)) + (at(6) + at(7)));
}

/// The U units first, first + kStride, ..., each a V of the arrays at kWidth
/// doubles a unit, unit i adding to partial vector i % R: turned kTurns times
/// together, since their rotations are independent and one unit's multiplies
/// fill the latency of another's. Each partial still adds its units in index order.
//   S' = S cr + C sr, C' = C cr - S sr (angle addition).
template <std::size_t U, std::size_t R, std::size_t kStride, class V>
[[gnu::always_inline]] inline void turn_units(double* __restrict s, double* __restrict c,
                                              const double* __restrict cr,
                                              const double* __restrict sr,
                                              const double* __restrict weight, std::size_t first,
                                              std::array<V, R>* __restrict value,
                                              std::array<V, R>* __restrict weighted) {
  constexpr std::size_t kWidth = simd::kLaneCount<V>;
  // The partials the units add to: unit u's is that of unit u % kDistinct.
  constexpr std::size_t kDistinct = kStride % R == 0 ? 1 : (U < R ? U : R);
  V qs[U], qc[U], qcr[U], qsr[U];
#pragma GCC unroll 16
  for (std::size_t u = 0; u < U; ++u) {
    const std::size_t at = (first + u * kStride) * kWidth;
    qs[u] = load<V>(s + at);
    qc[u] = load<V>(c + at);
    qcr[u] = load<V>(cr + at);
    qsr[u] = load<V>(sr + at);
  }
  for (std::size_t turn = 0; turn < kTurns; ++turn) {
#pragma GCC unroll 16
    for (std::size_t u = 0; u < U; ++u) {
      const V turned_sin = qs[u] * qcr[u] + qc[u] * qsr[u];
      qc[u] = qc[u] * qcr[u] - qs[u] * qsr[u];
      qs[u] = turned_sin;
    }
#pragma GCC unroll 16
    for (std::size_t d = 0; d < kDistinct; ++d) {
      const std::size_t partial = (first + d * kStride) % R;
      V sum = value[turn][partial], weighted_sum = weighted[turn][partial];
#pragma GCC unroll 16
      for (std::size_t u = d; u < U; u += kDistinct) {
        sum += qs[u];
        weighted_sum += load<V>(weight + (first + u * kStride) * kWidth) * qs[u];
      }
      value[turn][partial] = sum;
      weighted[turn][partial] = weighted_sum;
    }
  }
#pragma GCC unroll 16
  for (std::size_t u = 0; u < U; ++u) {
    const std::size_t at = (first + u * kStride) * kWidth;
    store(s + at, qs[u]);
    store(c + at, qc[u]);
  }
}

/// Turns each of n units (a multiple of R) kTurns times; value_total[j] and
/// weighted_total[j] get the sums of S and weight S after turn j (a double when
/// the partials are the elements of the R vectors, else a V). Units of a
/// component (R = kPartials) go U of one partial at a time, so that a turn adds
/// to a partial once; units of several components go U in a row.
template <class V, std::size_t R, std::size_t U, class Total>
[[gnu::always_inline]] inline void turn_and_sum(double* __restrict s, double* __restrict c,
                                                const double* __restrict cr,
                                                const double* __restrict sr,
                                                const double* __restrict weight, std::size_t n,
                                                Total* __restrict value_total,
                                                Total* __restrict weighted_total) {
  std::array<std::array<V, R>, kTurns> value{}, weighted{};
  if constexpr (R == kPartials) {
    for (std::size_t partial = 0; partial < R; ++partial) {
      std::size_t first = partial;
      for (; first + (U - 1) * R < n; first += U * R) {
        turn_units<U, R, R>(s, c, cr, sr, weight, first, value.data(), weighted.data());
      }
      for (; first < n; first += R) {
        turn_units<1, R, R>(s, c, cr, sr, weight, first, value.data(), weighted.data());
      }
    }
  } else {
    static_assert(U % R == 0);
    std::size_t first = 0;
    for (; first + U <= n; first += U) {
      turn_units<U, R, 1>(s, c, cr, sr, weight, first, value.data(), weighted.data());
    }
    for (; first < n; first += R) {
      turn_units<R, R, 1>(s, c, cr, sr, weight, first, value.data(), weighted.data());
    }
  }
  for (std::size_t turn = 0; turn < kTurns; ++turn) {
    value_total[turn] = fold(value[turn]);
    weighted_total[turn] = fold(weighted[turn]);
  }
}

#pragma GCC diagnostic pop

/// turn_and_sum for one scenario: n components (a multiple of kPartials); built for AVX2 and baseline x86-64, chosen at load time
/// (exogenous.cpp).
void turn_and_sum_one(double* s, double* c, const double* cr, const double* sr,
                      const double* weight, std::size_t n, double* value_total,
                      double* weighted_total);

}  // namespace spectrum_kernel

/// Adds a term's value to signal `signal` of `out` (0..5 the references, with
/// its rate and acceleration; 6..11 the disturbances).
template <class T>
void add_to_signal(std::size_t signal, const T& value, const T& rate, const T& acceleration,
                   ExogenousOf<T>& out) {
  if (signal < kChannels) {
    out.reference[signal] += value;
    out.reference_rate[signal] += rate;
    out.reference_acceleration[signal] += acceleration;
  } else {
    out.disturbance[signal - kChannels] += value;
  }
}

template <class T>
class SpectrumTermsOf {
 public:
  static constexpr long long kResyncSteps = 4096;
  /// Steps the block is turned on per pass (kResyncSteps is a multiple).
  static constexpr std::size_t kBlockSteps = spectrum_kernel::kTurns;
  static_assert(kResyncSteps % kBlockSteps == 0);

  explicit SpectrumTermsOf(double dt = 0.0) : dt_(dt) {}

  /// One component of the signal whose segment is open (end_signal closes it).
  void add_component(double omega, double amplitude, double phase)
    requires simd::kScalar<T>
  {
    const SinCos2 turn = sin_cos(simd::Double2{0.5 * omega * dt_, omega * dt_});
    omega_.push_back(omega);
    amplitude_.push_back(amplitude);
    phase_.push_back(phase);
    weight_.push_back(0.5 / turn.cos[0]);  // cos(half) > 0: w < pi / dt
    cos_full_.push_back(turn.cos[1]);
    sin_full_.push_back(turn.sin[1]);
  }
  /// The components added since the last call are `signal`'s, padded with zero
  /// components (a = 0 stays 0 under rotation) to a multiple of kPartials.
  void end_signal(std::size_t signal)
    requires simd::kScalar<T>
  {
    const std::size_t begin = segments_.empty() ? 0 : segments_.back().end;
    while ((omega_.size() - begin) % spectrum_kernel::kPartials != 0) add_component(0.0, 0.0, 0.0);
    segments_.push_back({signal, begin, omega_.size()});
    sin_.resize(omega_.size());
    cos_.resize(omega_.size());
    cache_.emplace_back();
  }

  /// The lanes of the terms of(0), of(1), ... (single-run ones, the same
  /// components), positioned at lane 0's step.
  template <class Of>
  static SpectrumTermsOf gather(Of&& of) {
    const auto& first = of(0);
    SpectrumTermsOf out(first.dt_);
    for (std::size_t k = 1; k < simd::kLaneCount<T>; ++k) {
      const auto& segments = of(k).segments_;
      bool same = segments.size() == first.segments_.size();
      for (std::size_t g = 0; same && g < segments.size(); ++g) {
        same = segments[g].signal == first.segments_[g].signal &&
               segments[g].begin == first.segments_[g].begin &&
               segments[g].end == first.segments_[g].end;
      }
      if (!same) throw std::logic_error("a batch's lanes have different spectrum components");
    }
    for (const auto& segment : first.segments_) {
      out.segments_.push_back({segment.signal, segment.begin, segment.end});
    }
    const std::size_t n = first.omega_.size();
    const auto lanes = [&](auto member) {
      std::vector<T> all(n);
      for (std::size_t i = 0; i < n; ++i) {
        all[i] = simd::gather<T>([&](std::size_t k) { return member(of(k))[i]; });
      }
      return all;
    };
    out.omega_ = lanes([](const auto& one) -> const auto& { return one.omega_; });
    out.amplitude_ = lanes([](const auto& one) -> const auto& { return one.amplitude_; });
    out.phase_ = lanes([](const auto& one) -> const auto& { return one.phase_; });
    out.weight_ = lanes([](const auto& one) -> const auto& { return one.weight_; });
    out.cos_full_ = lanes([](const auto& one) -> const auto& { return one.cos_full_; });
    out.sin_full_ = lanes([](const auto& one) -> const auto& { return one.sin_full_; });
    out.sin_.resize(n);
    out.cos_.resize(n);
    out.cache_.resize(out.segments_.size());
    if (!out.segments_.empty()) out.seek(first.step_);
    return out;
  }

  [[nodiscard]] bool empty() const { return segments_.empty(); }

  /// Positions the phasors at t_k = k dt (evaluated directly).
  void seek(long long k) {
    step_ = k;
    if (!segments_.empty()) resync();
  }
  /// Moves from t_k to t_{k+1}: the next entry of the cache, turned on every
  /// kBlockSteps steps, directly every kResyncSteps steps.
  void advance() {
    ++step_;
    if (segments_.empty() || step_ - cache_first_ < static_cast<long long>(kBlockSteps)) return;
    // The cache is used up; the phasors are at t_step_.
    if (step_ - resync_step_ >= kResyncSteps) {
      resync();
      return;
    }
    for (Cache& cache : cache_) cache[0] = cache[kBlockSteps];
    cache_first_ = step_;
    fill_cache();
  }

  /// Adds the sums at t_k, or at its midpoint, to the signals.
  void add_to(bool midpoint, ExogenousOf<T>& out) const {
    const auto add = [&out](std::size_t signal, const Value& sums) {
      add_to_signal(signal, sums.value, sums.rate, sums.acceleration, out);
    };
    const auto j = static_cast<std::size_t>(step_ - cache_first_);
    for (std::size_t g = 0; g < segments_.size(); ++g) {
      const Cache& cache = cache_[g];
      const std::size_t signal = segments_[g].signal;
      if (!midpoint) {
        add(signal, cache[j].at_step);
      } else if (signal >= kChannels) {
        out.disturbance[signal - kChannels] += cache[j].weighted.value + cache[j + 1].weighted.value;
      } else {
        // sin(x + h/2) = (sin x + sin(x + h)) / (2 cos(h/2)), and alike for cos.
        const Value &now = cache[j].weighted, &next = cache[j + 1].weighted;
        add(signal, {now.value + next.value, now.rate + next.rate,
                     now.acceleration + next.acceleration});
      }
    }
  }

 private:
  template <class>
  friend class SpectrumTermsOf;

  /// The components of one signal: [begin, end) of the arrays.
  struct Segment {
    std::size_t signal, begin, end;
  };
  /// Sum S, sum w C, -sum w^2 S (value, rate, acceleration).
  struct Value {
    T value{}, rate{}, acceleration{};
  };
  /// One signal's sums at one step, and the same weighted by the midpoint weight.
  struct Sums {
    Value at_step, weighted;
  };
  /// Per segment, the sums at steps cache_first_ + 0 ... + kBlockSteps.
  using Cache = std::array<Sums, kBlockSteps + 1>;

  [[nodiscard]] double time() const { return static_cast<double>(step_) * dt_; }

  /// A phasor's share of a reference's sums: S, w C, -w^2 S, each also weighted.
  static void add_phasor(T s, T c, T omega, T weight, Sums& sums) {
    const Value share{s, omega * c, -omega * omega * s};
    sums.at_step.value += share.value;
    sums.at_step.rate += share.rate;
    sums.at_step.acceleration += share.acceleration;
    sums.weighted.value += weight * share.value;
    sums.weighted.rate += weight * share.rate;
    sums.weighted.acceleration += weight * share.acceleration;
  }

  /// The phasors directly at t_step_, and the cache's first entry from them.
  void resync() {
    const double t = time();
    if constexpr (simd::kScalar<T>) {
      // Two components an evaluation: each segment has a whole number of partials.
      static_assert(spectrum_kernel::kPartials % 2 == 0);
      for (std::size_t i = 0; i < omega_.size(); i += 2) {
        const SinCos2 phasor = sin_cos(
            simd::Double2{omega_[i] * t + phase_[i], omega_[i + 1] * t + phase_[i + 1]});
        for (std::size_t k = 0; k < 2; ++k) {
          sin_[i + k] = amplitude_[i + k] * phasor.sin[k];
          cos_[i + k] = amplitude_[i + k] * phasor.cos[k];
        }
      }
    } else {  // each lane as in the single run: sin_cos's lanes are independent
      for (std::size_t i = 0; i < omega_.size(); ++i) {
        const SinCosOf<T> phasor = sin_cos(omega_[i] * t + phase_[i]);
        sin_[i] = amplitude_[i] * phasor.sin;
        cos_[i] = amplitude_[i] * phasor.cos;
      }
    }
    for (std::size_t g = 0; g < segments_.size(); ++g) {
      Sums& first = cache_[g][0];
      first = {};
      for (std::size_t i = segments_[g].begin; i < segments_[g].end; ++i) {
        add_phasor(sin_[i], cos_[i], omega_[i], weight_[i], first);
      }
    }
    cache_first_ = step_;
    resync_step_ = step_;
    fill_cache();
  }

  /// Turns the phasors kBlockSteps steps on, filling the cache's entries 1...
  void fill_cache() {
    constexpr std::size_t kTurns = kBlockSteps;
    for (std::size_t g = 0; g < segments_.size(); ++g) {
      Cache& cache = cache_[g];
      const std::size_t b = segments_[g].begin, end = segments_[g].end;
      if (segments_[g].signal >= kChannels) {
        // A disturbance: the values only, vectorised.
        std::array<T, kTurns> value, weighted;
        const auto at = [](auto& array, std::size_t i) {
          return reinterpret_cast<const double*>(&array[i]);
        };
        double* const s = reinterpret_cast<double*>(&sin_[b]);
        double* const c = reinterpret_cast<double*>(&cos_[b]);
        if constexpr (simd::kScalar<T>) {
          spectrum_kernel::turn_and_sum_one(s, c, at(cos_full_, b), at(sin_full_, b),
                                            at(weight_, b), end - b, value.data(),
                                            weighted.data());
        } else {
          // Four units of a 512-bit vector, two of narrower ones, in the registers.
          constexpr std::size_t kUnits = simd::kLaneCount<T> >= 8 ? 4 : 2;
          spectrum_kernel::turn_and_sum<T, spectrum_kernel::kPartials, kUnits>(
              s, c, at(cos_full_, b), at(sin_full_, b), at(weight_, b), end - b, value.data(),
              weighted.data());
        }
        for (std::size_t turn = 0; turn < kTurns; ++turn) {
          cache[turn + 1].at_step.value = value[turn];
          cache[turn + 1].weighted.value = weighted[turn];
        }
        continue;
      }
      // A reference: the rate and acceleration too (rare; not vectorised over components).
      for (std::size_t turn = 1; turn <= kTurns; ++turn) cache[turn] = {};
      for (std::size_t i = b; i < end; ++i) {
        T s = sin_[i], c = cos_[i];
        for (std::size_t turn = 1; turn <= kTurns; ++turn) {
          const T turned_sin = s * cos_full_[i] + c * sin_full_[i];
          c = c * cos_full_[i] - s * sin_full_[i];
          s = turned_sin;
          add_phasor(s, c, omega_[i], weight_[i], cache[turn]);
        }
        sin_[i] = s;
        cos_[i] = c;
      }
    }
  }

  double dt_;
  long long step_ = 0;
  long long cache_first_ = 0;  // the step of the cache's entry 0
  long long resync_step_ = 0;  // the step of the last direct evaluation
  // Per component: the phasor a (sin, cos)(w t + p), its rotation by w dt, the
  // midpoint weight 1 / (2 cos(w dt / 2)), and what the direct evaluation needs.
  std::vector<T> sin_, cos_;
  std::vector<T> cos_full_, sin_full_, weight_;
  std::vector<T> omega_, phase_, amplitude_;
  std::vector<Segment> segments_;
  std::vector<Cache> cache_;  // one per segment
};

}  // namespace quadsim
