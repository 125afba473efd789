// Sines and cosines for the whole loop (SPEC §4, §5.4, §12, §13.1): attitude mode's
// four angles at every stage, the paper's cos(phi) cos(theta), the signals' phasors
// and gusts, the sensor's Box-Muller cosines. SLEEF's deterministic sincos
// (elementary.hpp) gives the same guarantee at about 3.7 times the cost
// (docs/design.md, "Elementary functions"), so this is kept.
//
// Method: x = n pi/2 + r with n = round(x 2/pi) and r + r_lo by Cody-Waite (pi/2 in
// three parts, n P1 and n P2 exact for |n| < 2^20); sin r and cos r from their
// Taylor series to r^17 and r^16 (the first omitted term is below 1e-19 on |r| <=
// pi/4), in Estrin's scheme; the quadrant n mod 4 picks and signs them. When every
// |x| <= pi/4 (attitude mode's usual case) there is nothing to reduce, and reducing
// would give the same bits. Error: below 1 ulp of the exact value for |x| < 2^20
// pi/2 (tests/test_sincos.cpp); a lane beyond that, NaN or an infinity takes
// SLEEF's sincos. Plain IEEE arithmetic in a fixed order (no FMA contraction: the
// core builds with -ffp-contract=off), lane by lane on vectors of any width (simd.hpp), so
// that a value depends on its own argument only: not on the other lanes, the
// machine or how many scenarios run together.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include "quadsim/core/coefficients.hpp"
#include "quadsim/core/elementary.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

struct SinCos4 {
  std::array<double, 4> sin{};
  std::array<double, 4> cos{};
};

namespace detail {

// 1/k! for k = 2..17, rounded to double.
inline constexpr double kInverseFactorial[] = {
    1.0 / 2,           1.0 / 6,           1.0 / 24,          1.0 / 120,
    1.0 / 720,         1.0 / 5040,        1.0 / 40320,       1.0 / 362880,
    1.0 / 3628800,     1.0 / 39916800,    1.0 / 479001600,   1.0 / 6227020800,
    1.0 / 87178291200, 1.0 / 1307674368000, 1.0 / 20922789888000, 1.0 / 355687428096000,
};
/// (-1)^floor(k/2) / k!, the coefficient of r^k in sin r (k odd) and cos r (k even).
inline constexpr double taylor_term(int k) {
  return (k / 2) % 2 == 0 ? kInverseFactorial[k - 2] : -kInverseFactorial[k - 2];
}

/// sin and cos of r + r_lo for |r| <= pi/4 (r_lo = 0 unless kLowPart), lane by lane.
template <bool kLowPart, class Double2>
[[gnu::always_inline]] inline void sin_cos_reduced(Double2 r, Double2 r_lo, Double2& sin_r,
                                                   Double2& cos_r) {
  // sin r = r + r^3 S(r^2), cos r = 1 - r^2/2 + r^4 C(r^2); Estrin's scheme, whose
  // chain of dependent operations is half Horner's. The coefficients, 1/2 and 1
  // are read from memory (coefficients.hpp).
  constexpr auto t = taylor_term;
  static constexpr auto kTable = coefficients<Double2, 17>(
      {t(3), t(5), t(7), t(9), t(11), t(13), t(15), t(17), t(4), t(6), t(8), t(10), t(12),
       t(14), t(16), 0.5, 1.0});
  const auto& c = from_memory(kTable).c;
  const Double2 &s3 = c[0], &s5 = c[1], &s7 = c[2], &s9 = c[3], &s11 = c[4], &s13 = c[5],
                &s15 = c[6], &s17 = c[7], &c4 = c[8], &c6 = c[9], &c8 = c[10], &c10 = c[11],
                &c12 = c[12], &c14 = c[13], &c16 = c[14], &half = c[15], &one = c[16];
  const Double2 z = r * r;
  const Double2 z2 = z * z;
  const Double2 z4 = z2 * z2;
  const Double2 sin_tail = ((s3 + s5 * z) + (s7 + s9 * z) * z2) +
                           ((s11 + s13 * z) + (s15 + s17 * z) * z2) * z4;
  const Double2 cos_tail = ((c4 + c6 * z) + (c8 + c10 * z) * z2) +
                           ((c12 + c14 * z) + c16 * z2) * z4;
  // cos r sums w = 1 - r^2/2 with the part of it that w rounded away. With r_lo,
  // sin(r + r_lo) = sin r + r_lo cos r and cos(r + r_lo) = cos r - r_lo sin r to
  // first order, with cos r ~ w and sin r ~ r there.
  const Double2 half_z = z * half;
  const Double2 w = one - half_z;
  if constexpr (kLowPart) {
    sin_r = r + (r * z * sin_tail + r_lo * w);
    cos_r = w + (((one - w) - half_z) + (z2 * cos_tail - r * r_lo));
  } else {
    sin_r = r + r * z * sin_tail;
    cos_r = w + (((one - w) - half_z) + z2 * cos_tail);
  }
}

/// sin and cos of every lane's angle of any size below 2^20 pi/2.
template <class Double2>
[[gnu::always_inline]] inline void sin_cos_reducing(Double2 x, Double2& sin_x, Double2& cos_x) {
  using Bits2 = simd::BitsOf<Double2>;
  constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
  constexpr double kPiOver2Part1 = 0x1.921fb544p+0;   // pi/2 to 33 bits
  constexpr double kPiOver2Part2 = 0x1.0b4611a6p-34;  // its next 33 bits
  constexpr double kPiOver2Part3 = 0x1.3198a2e037073p-69;
  constexpr double kRoundingShift = 0x1.8p52;  // (y + 1.5 2^52) - 1.5 2^52 rounds y
  const Double2 shifted = x * kTwoOverPi + kRoundingShift;
  const Double2 n = shifted - kRoundingShift;
  // The shifted value's low mantissa bits are n's two's complement: n mod 4.
  const Bits2 quadrant = std::bit_cast<Bits2>(shifted);
  // x - n P1 is exact, and so is n P2; (a - r_a) - b recovers what a - b rounded
  // away. With n P3 the low part can exceed r's ulp: the pair is renormalised.
  const Double2 a = x - n * kPiOver2Part1;
  const Double2 b = n * kPiOver2Part2;
  const Double2 r_a = a - b;
  const Double2 r_a_lo = ((a - r_a) - b) - n * kPiOver2Part3;
  const Double2 r = r_a + r_a_lo;
  const Double2 r_lo = r_a_lo - (r - r_a);
  Double2 sin_r, cos_r;
  sin_cos_reduced<true>(r, r_lo, sin_r, cos_r);
  // Quadrant n mod 4: sin x = s, c, -s, -c and cos x = c, -s, -c, s.
  const Bits2 swap = -(quadrant & 1);
  const Bits2 s_bits = std::bit_cast<Bits2>(sin_r);
  const Bits2 c_bits = std::bit_cast<Bits2>(cos_r);
  const Bits2 sign_of_sin = (quadrant & 2) << 62;
  const Bits2 sign_of_cos = ((quadrant + 1) & 2) << 62;
  sin_x = std::bit_cast<Double2>(((s_bits & ~swap) | (c_bits & swap)) ^ sign_of_sin);
  cos_x = std::bit_cast<Double2>(((c_bits & ~swap) | (s_bits & swap)) ^ sign_of_cos);
}

}  // namespace detail

/// sin and cos of every lane of a vector V.
template <class V>
struct SinCosOf {
  V sin;
  V cos;
};
using SinCos2 = SinCosOf<simd::Double2>;

template <class V>
[[gnu::always_inline]] inline SinCosOf<V> sin_cos(V x) {
  constexpr double kPiOver4 = 0x1.921fb54442d18p-1;  // pi/4 rounded down
  // |x| < 2^20 pi/2 as |x| <= the double below it.
  constexpr double kLargestReducible = 0x1.921fb54442d17p20;
  static_assert(0x1p20 * 1.5707963267948966 - kLargestReducible == 0x1p-32);
  // Both ranges tested on all lanes at once (simd.hpp).
  const V magnitude = simd::abs_of(x);
  SinCosOf<V> out;
  if (simd::all_at_most(magnitude, kPiOver4)) {
    detail::sin_cos_reduced<false>(x, V{}, out.sin, out.cos);
    return out;
  }
  detail::sin_cos_reducing(x, out.sin, out.cos);
  simd::outside_range(magnitude, kLargestReducible,
                      [&](std::size_t lane) __attribute__((always_inline)) {
                        const elementary::SinCos library = elementary::sin_cos(x[lane]);
                        out.sin[lane] = library.sin;
                        out.cos[lane] = library.cos;
                      });
  return out;
}

/// sin and cos of four angles.
[[gnu::always_inline]] inline SinCos4 sin_cos(const std::array<double, 4>& angle) {
  // The two halves built from registers: a vector loaded across two just-stored
  // doubles would wait for the stores to retire.
  const SinCos2 low = sin_cos(simd::Double2{angle[0], angle[1]});
  const SinCos2 high = sin_cos(simd::Double2{angle[2], angle[3]});
  SinCos4 out;
  out.sin = {low.sin[0], low.sin[1], high.sin[0], high.sin[1]};
  out.cos = {low.cos[0], low.cos[1], high.cos[0], high.cos[1]};
  return out;
}

/// sin and cos of one angle (the same bits as in any lane of the forms above).
[[gnu::always_inline]] inline elementary::SinCos sin_cos(double angle) {
  const SinCos2 both = sin_cos(simd::Double2{angle, angle});
  return {both.sin[0], both.cos[0]};
}
[[nodiscard]] inline double sine(double angle) { return sin_cos(angle).sin; }
[[nodiscard]] inline double cosine(double angle) { return sin_cos(angle).cos; }

}  // namespace quadsim
