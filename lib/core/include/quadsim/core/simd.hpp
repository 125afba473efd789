// Doubles as lanes of one value, through GCC's and Clang's vector extensions
// (docs/design.md, "The lane type"). Each operation is the same IEEE operation
// on every lane as scalar code would do, so a lane's value depends on its own
// arguments only.
//
// - Double2: two doubles, one SSE2 register (the baseline of x86-64) or one NEON
//   register. Besides arithmetic, the loop uses it to store two results at once:
//   a 16-byte load of two doubles that were stored one at a time cannot take them
//   from the store buffer and waits until both stores retire (docs/performance.md,
//   "Stores the way they are loaded").
// - Lanes<L>: the value type of a batch of L scenarios (batch.hpp); Lanes<1> is
//   double itself, the single run. The helpers below (select, abs_of, sqrt_of,
//   max_of, ...) are written once for both.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace quadsim::simd {

using Double2 = double __attribute__((vector_size(16)));

/// Stores `pair` to to[0], to[1] with one store.
[[gnu::always_inline]] inline void store(double* to, Double2 pair) {
  std::memcpy(to, &pair, sizeof pair);
}

/// Stores the lanes of `value` to to[0], to[1], ... with one store.
template <class V>
[[gnu::always_inline]] inline void store_lanes(double* to, V value) {
  std::memcpy(to, &value, sizeof value);
}

template <std::size_t L>
struct VectorOf {
  using type [[gnu::vector_size(L * sizeof(double))]] = double;
  using bits [[gnu::vector_size(L * sizeof(double))]] = std::int64_t;
};
template <>
struct VectorOf<1> {
  using type = double;
  using bits = std::int64_t;
};

/// L doubles, one scenario a lane.
template <std::size_t L>
using Lanes = typename VectorOf<L>::type;

/// The lane count of a lane type (1 for double).
template <class T>
inline constexpr std::size_t kLaneCount = sizeof(T) / sizeof(double);

template <class T>
inline constexpr bool kScalar = std::is_same_v<T, double>;

/// The integer lanes of T (bit patterns, comparison results).
template <class T>
using BitsOf = typename VectorOf<kLaneCount<T>>::bits;
/// What a comparison of two T gives: bool for double, all-ones/zero lanes else.
template <class T>
using MaskOf = std::conditional_t<kScalar<T>, bool, BitsOf<T>>;

template <class T>
[[gnu::always_inline]] inline T broadcast(double value) {
  if constexpr (kScalar<T>) {
    return value;
  } else {
    // value - 0 is value in every lane, -0 included (0 + value would make it +0).
    return value - T{};
  }
}

/// `value` as lanes of T: itself, or one double in every lane (a batch's
/// signals when all its lanes share them).
template <class T, class V>
[[gnu::always_inline]] inline T lanes_of(V value) {
  if constexpr (std::is_same_v<V, T>) {
    return value;
  } else {
    static_assert(std::is_same_v<V, double>);
    return broadcast<T>(value);
  }
}

template <class T>
[[gnu::always_inline]] inline double lane(const T& value, std::size_t k) {
  if constexpr (kScalar<T>) {
    return value;
  } else {
    return value[k];
  }
}

template <class T>
[[gnu::always_inline]] inline void set_lane(T& value, std::size_t k, double x) {
  if constexpr (kScalar<T>) {
    value = x;
  } else {
    value[k] = x;
  }
}

/// The lane type whose lane k is `of(k)`.
template <class T, class Of>
[[gnu::always_inline]] inline T gather(Of&& of) {
  T out{};
  for (std::size_t k = 0; k < kLaneCount<T>; ++k) set_lane(out, k, of(k));
  return out;
}

/// mask ? a : b, lane by lane.
template <class T>
[[gnu::always_inline]] inline T select(MaskOf<T> mask, T a, T b) {
  return mask ? a : b;
}

/// Whether lane k of a mask is set.
template <class M>
[[gnu::always_inline]] inline bool is_set(const M& mask, std::size_t k) {
  if constexpr (std::is_same_v<M, bool>) {
    return mask;
  } else {
    return mask[k] != 0;
  }
}

/// Whether every lane of a mask is set: one movemask (or AVX-512F test) of the
/// comparison's lanes rather than a compare and branch per lane.
template <class M>
[[gnu::always_inline]] inline bool all(const M& mask) {
  if constexpr (std::is_same_v<M, bool>) {
    return mask;
  } else {
    constexpr std::size_t n = sizeof(M) / sizeof(std::int64_t);
#if defined(__AVX512F__)
    if constexpr (n == 8) {
      const __m512i bits = std::bit_cast<__m512i>(mask);
      return _mm512_test_epi64_mask(bits, bits) == 0xFF;
    }
#endif
#if defined(__AVX__)
    if constexpr (n == 4) return _mm256_movemask_pd(std::bit_cast<__m256d>(mask)) == 0xF;
#endif
#if defined(__SSE2__)
    if constexpr (n == 2) return _mm_movemask_pd(std::bit_cast<__m128d>(mask)) == 0x3;
#endif
    std::int64_t folded = -1;
    for (std::size_t k = 0; k < n; ++k) folded &= mask[k];
    return folded != 0;
  }
}

/// all(x <= bound), NaN lanes false. On AVX-512 the comparison goes straight into
/// a mask register: all() of the vector `x <= bound` costs two instructions more
/// (GCC 12 builds the vector from the mask, then tests it).
template <class V>
[[gnu::always_inline]] inline bool all_at_most(V x, double bound) {
#if defined(__AVX512F__)
  if constexpr (kLaneCount<V> == 8) {
    return _mm512_cmp_pd_mask(std::bit_cast<__m512d>(x), _mm512_set1_pd(bound), _CMP_LE_OS) ==
           0xFF;
  }
#endif
  return all(x <= bound);
}

/// A set of lanes, bit k lane k (8 lanes at most).
using LaneBits = std::uint8_t;

/// The lanes where !(x > bound), NaN included, or !(x >= bound) with kOrEqual:
/// on AVX-512F one comparison into a mask register, which a vector of the
/// comparison's lanes would be made from and tested again.
template <bool kOrEqual, class V>
[[gnu::always_inline]] inline LaneBits lanes_failing_bound(V x, double bound) {
  constexpr std::size_t n = kLaneCount<V>;
  static_assert(n >= 2 && n <= 8);
#if defined(__AVX512F__)
  if constexpr (n == 8) {
    return _mm512_cmp_pd_mask(std::bit_cast<__m512d>(x), _mm512_set1_pd(bound),
                              kOrEqual ? _CMP_NGE_UQ : _CMP_NGT_UQ);
  }
#endif
#if defined(__AVX__)
  if constexpr (n == 4) {
    return static_cast<LaneBits>(_mm256_movemask_pd(_mm256_cmp_pd(
        std::bit_cast<__m256d>(x), _mm256_set1_pd(bound), kOrEqual ? _CMP_NGE_UQ : _CMP_NGT_UQ)));
  }
#endif
  unsigned bits = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool beyond = kOrEqual ? x[k] >= bound : x[k] > bound;
    bits |= beyond ? 0U : 1U << k;
  }
  return static_cast<LaneBits>(bits);
}
/// The lanes where !(x > bound), NaN included.
template <class V>
[[gnu::always_inline]] inline LaneBits lanes_not_above(V x, double bound) {
  return lanes_failing_bound<false>(x, bound);
}
/// The lanes where !(x >= bound), NaN included.
template <class V>
[[gnu::always_inline]] inline LaneBits lanes_not_at_least(V x, double bound) {
  return lanes_failing_bound<true>(x, bound);
}

/// fallback(k) for every lane k where !(x[k] <= bound) (NaN included): the
/// elementary functions' way to the library's value outside their polynomial's
/// range (sincos.hpp, exponential.hpp, arcsine.hpp). The common case, every lane
/// in range, is one test: a compare and branch per lane cost a batch's right-hand
/// side more than the polynomial.
template <class V, class Fallback>
[[gnu::always_inline]] inline void outside_range(V x, double bound, Fallback&& fallback) {
  // A batch's fallback (4 or 8 lanes) marked unlikely: the 8-lane attitude grid
  // 1162 -> 1056 ms CPU time (6 alternating runs). Not in a single run's pairs:
  // there the hint cost case 3 1.1 % more instructions (callgrind).
  if constexpr (kLaneCount<V> > 2) {
    if (all_at_most(x, bound)) [[likely]] return;
  } else {
    if (all_at_most(x, bound)) return;
  }
  for (std::size_t k = 0; k < kLaneCount<V>; ++k) {
    if (!(lane(x, k) <= bound)) fallback(k);
  }
}

/// |x|: the sign bit cleared, as std::abs does (NaN too).
template <class T>
[[gnu::always_inline]] inline T abs_of(T x) {
  if constexpr (kScalar<T>) {
    return std::abs(x);
  } else {
    return std::bit_cast<T>(std::bit_cast<BitsOf<T>>(x) & INT64_MAX);
  }
}

/// copysign(magnitude, sign) lane by lane.
template <class T>
[[gnu::always_inline]] inline T copysign_of(T magnitude, T sign) {
  if constexpr (kScalar<T>) {
    return std::copysign(magnitude, sign);
  } else {
    return std::bit_cast<T>((std::bit_cast<BitsOf<T>>(magnitude) & INT64_MAX) |
                            (std::bit_cast<BitsOf<T>>(sign) & INT64_MIN));
  }
}

/// The correctly rounded square root of every lane (IEEE's sqrt, one instruction).
template <class T>
[[gnu::always_inline]] inline T sqrt_of(T x) {
  if constexpr (kScalar<T>) {
    return std::sqrt(x);
#if defined(__AVX512F__)
  } else if constexpr (kLaneCount<T> == 8) {
#if defined(__clang__)
    return std::bit_cast<T>(_mm512_sqrt_pd(std::bit_cast<__m512d>(x)));
#else
    // The builtin: GCC 12's _mm512_sqrt_pd warns of its own undefined operand.
    return std::bit_cast<T>(__builtin_ia32_sqrtpd512_mask(
        std::bit_cast<__m512d>(x), std::bit_cast<__m512d>(x), static_cast<__mmask8>(-1),
        _MM_FROUND_CUR_DIRECTION));
#endif
#endif
#if defined(__AVX__)
  } else if constexpr (kLaneCount<T> == 4) {
    return std::bit_cast<T>(_mm256_sqrt_pd(std::bit_cast<__m256d>(x)));
#endif
#if defined(__SSE2__)
  } else if constexpr (kLaneCount<T> == 2) {
    return std::bit_cast<T>(_mm_sqrt_pd(std::bit_cast<__m128d>(x)));
#endif
  } else {
    T out;
    for (std::size_t k = 0; k < kLaneCount<T>; ++k) out[k] = std::sqrt(x[k]);
    return out;
  }
}

/// std::max(a, b) lane by lane: (a < b) ? b : a, so a NaN in b gives a.
template <class T>
[[gnu::always_inline]] inline T max_of(T a, T b) {
#if defined(__AVX512F__)
  // maxpd(b, a) is b > a ? b : a, the same lanes (NaN and -0 included), in one
  // instruction: GCC 12 makes of the select a compare into a mask and a masked
  // move, on the chain from the position law to the tilt and the rotor speeds.
  // (The masked form with every lane set: GCC 12's unmasked one warns of its own
  // undefined operand, see sqrt_of.)
  if constexpr (kLaneCount<T> == 8) {
    const __m512d first = std::bit_cast<__m512d>(b);
    return std::bit_cast<T>(_mm512_mask_max_pd(first, 0xFF, first, std::bit_cast<__m512d>(a)));
  }
#endif
  return select<T>(a < b, b, a);
}
/// std::min(a, b) lane by lane: (b < a) ? b : a.
template <class T>
[[gnu::always_inline]] inline T min_of(T a, T b) {
#if defined(__AVX512F__)
  if constexpr (kLaneCount<T> == 8) {  // minpd(b, a) is b < a ? b : a (max_of)
    const __m512d first = std::bit_cast<__m512d>(b);
    return std::bit_cast<T>(_mm512_mask_min_pd(first, 0xFF, first, std::bit_cast<__m512d>(a)));
  }
#endif
  return select<T>(b < a, b, a);
}
/// std::clamp(x, lo, hi) lane by lane: x < lo ? lo : (hi < x ? hi : x), with bounds
/// of each lane's own, lo <= hi.
template <class T>
[[gnu::always_inline]] inline T clamp_lanes(T x, T lo, T hi) {
  if constexpr (kScalar<T>) {
    // A single run's std::clamp, whose branches GCC keeps: helix_attitude with
    // rotors 86.2 ms against 88.8 ms with the selects (hyperfine, alternating).
    return std::clamp(x, lo, hi);
  } else {
    // The same lanes as std::clamp: where x < lo, hi < x is false (lo <= hi),
    // and elsewhere the bound hi is not below lo. As a minpd and a maxpd, which
    // GCC 12 makes of min_of and max_of, where it made two compares and two blends
    // of the selects, on the chain from the position law to the tilt.
    return max_of<T>(min_of<T>(x, hi), lo);
  }
}
/// std::clamp(x, lo, hi) lane by lane, lo <= hi.
template <class T>
[[gnu::always_inline]] inline T clamp_of(T x, double lo, double hi) {
  return clamp_lanes<T>(x, broadcast<T>(lo), broadcast<T>(hi));
}

}  // namespace quadsim::simd
