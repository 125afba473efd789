// e^x for the tanh law's 1 - 2 / (e^{2x} + 1) (SPEC §5.1) and the command filter's
// ZOH decay (SPEC §13.3), inline: SLEEF's exp (elementary.hpp) gives the same
// guarantee through a call into the shared library, which the attitude loop's
// longest chain of dependent operations waits for (docs/design.md, "Elementary
// functions").
//
// Method: x = k ln 2 + r with k = round(x / ln 2) and r by Cody-Waite (ln 2 in two
// parts, k ln2_hi exact for |k| < 2^21), |r| <= ln 2 / 2; e^r = 1 + (r + r^2 Q(r))
// with Q the Taylor series to r^13 (the first omitted term is below 5e-18), in
// Estrin's scheme; 2^k from its exponent bits (8 lanes: vscalefpd, the same
// product). Error below 1 ulp for |x| <= 708 (tests/test_elementary.cpp); a lane
// beyond, or NaN, takes SLEEF's exp. Plain
// IEEE arithmetic in a fixed order (-ffp-contract=off), lane by lane, so that a
// value depends on its own argument only.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include "quadsim/core/elementary.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

namespace detail {

/// e^r = 1 + (r + r^2 Q(r)) for r = x - k ln 2 (Cody-Waite), k an integer.
template <class Double2>
[[gnu::always_inline]] inline Double2 reduced_exponential(Double2 x, Double2 k) {
  constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
  constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
  const Double2 r = (x - k * kLn2Hi) - k * kLn2Lo;
  const Double2 r2 = r * r;
  const Double2 r4 = r2 * r2;
  const Double2 r8 = r4 * r4;
  constexpr double c2 = 1.0 / 2, c3 = 1.0 / 6, c4 = 1.0 / 24, c5 = 1.0 / 120, c6 = 1.0 / 720,
                   c7 = 1.0 / 5040, c8 = 1.0 / 40320, c9 = 1.0 / 362880, c10 = 1.0 / 3628800,
                   c11 = 1.0 / 39916800, c12 = 1.0 / 479001600, c13 = 1.0 / 6227020800;
  const Double2 q = ((c2 + c3 * r) + (c4 + c5 * r) * r2) +
                    ((c6 + c7 * r) + (c8 + c9 * r) * r2) * r4 +
                    ((c10 + c11 * r) + (c12 + c13 * r) * r2) * r8;
  return 1.0 + (r + r2 * q);
}

}  // namespace detail

/// e^x of every lane of a vector (simd.hpp).
template <class Double2>
[[gnu::always_inline]] inline Double2 exponential(Double2 x) {
  using Bits2 = simd::BitsOf<Double2>;
  constexpr double kLog2e = 0x1.71547652b82fep0;
  constexpr double kRoundingShift = 0x1.8p52;  // (y + 1.5 2^52) - 1.5 2^52 rounds y
  constexpr double kReducible = 708.0;         // 2^k stays a normal number
  const Double2 y = x * kLog2e;
  Double2 out;
#if defined(__AVX512F__)
  if constexpr (simd::kLaneCount<Double2> == 8) {
    // The same k, rounded to nearest even by one vrndscalepd (the shift's add and
    // subtract round any |y| < 2^51 alike), and the same product e^r 2^k by one
    // vscalefpd (exact where it is normal, as the multiplication by 2^k is): three
    // instructions fewer, one fewer on the tanh law's chain.
    // (The masked forms with every lane set: see simd::max_of.)
    const __m512d y_512 = std::bit_cast<__m512d>(y);
    const __m512d k = _mm512_mask_roundscale_pd(y_512, 0xFF, y_512,
                                                _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const __m512d e_r =
        std::bit_cast<__m512d>(detail::reduced_exponential(x, std::bit_cast<Double2>(k)));
    out = std::bit_cast<Double2>(_mm512_mask_scalef_pd(e_r, 0xFF, e_r, k));
  } else
#endif
  {
    const Double2 shifted = y + kRoundingShift;
    const Double2 e_r = detail::reduced_exponential(x, shifted - kRoundingShift);
    // The shifted value's low mantissa bits are k's two's complement.
    const Bits2 exponent =
        std::bit_cast<Bits2>(shifted) - std::bit_cast<Bits2>(Double2{} + kRoundingShift);
    out = e_r * std::bit_cast<Double2>((exponent + 1023) << 52);
  }
  // |x| <= 708 is false for NaN too.
  simd::outside_range(simd::abs_of(x), kReducible,
                      [&](std::size_t lane) __attribute__((always_inline)) {
                        out[lane] = elementary::exp(x[lane]);
                      });
  return out;
}

/// e^x of one value (the same bits as in either lane of the pair form).
[[gnu::always_inline]] inline double exponential(double x) {
  return exponential(simd::Double2{x, x})[0];
}

}  // namespace quadsim
