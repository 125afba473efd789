// Arcsines of the two tilt commands in one evaluation, for attitude mode (SPEC §5.4,
// §13.1): phi_c = asin(.) and theta_c = asin(.) at every stage, where two glibc asin
// calls were an eighth of that loop's time though a twenty-fifth of its
// instructions: they lie on the chain from the position law through the attitude
// law to U2, U3 (docs/performance.md, "Attitude mode with rotors").
//
// Method: for |x| <= 1/2, asin x = x + x z P(z) with z = x^2, P the degree-12
// Chebyshev interpolant of (asin sqrt(z) - sqrt(z)) / z^(3/2) on [0, 1/4]
// (scripts/fit_arcsine.py prints its coefficients; its own error is below 2e-17),
// in Estrin's scheme. The correction x z P(z) is under 5 % of x, so the result is
// within 1 ulp of the exact value (tests/test_arcsine.cpp). A lane with z > 1/4,
// or NaN, takes SLEEF's asin (elementary.hpp); each lane's value depends on its own
// argument only. Plain IEEE arithmetic in a fixed order (-ffp-contract=off), lane
// by lane on SSE2 (or NEON) vectors, so that every build on every machine gives one
// result. Kept rather than SLEEF's asin everywhere: under a quarter of its cost
// (docs/design.md, "Elementary functions").
#pragma once

#include "quadsim/core/coefficients.hpp"
#include "quadsim/core/elementary.hpp"
#include "quadsim/core/simd.hpp"

namespace quadsim {

/// asin of every lane of x (Double2, or a batch's lanes of one angle), given
/// x_sq = x^2 to within a few ulp: a caller that has x = w / sqrt(c) can pass
/// w^2 / c, which does not wait for the square root.
template <class V>
[[gnu::always_inline]] inline V arcsine(V x, V x_sq) {
  using Double2 = V;
  // P(z) = sum c_k z^k (scripts/fit_arcsine.py); c_0 = 1/6 and c_1 = 3/40 as in
  // the Taylor series, the others fitted. Read from memory (coefficients.hpp).
  static constexpr auto kTable = coefficients<V, 13>(
      {0x1.5555555555556p-3, 0x1.3333333332ecap-4, 0x1.6db6db6e31f13p-5,
       0x1.f1c71c1db0623p-6, 0x1.6e8bb1c8209a2p-6, 0x1.1c4d35cf95421p-6,
       0x1.c9cf07674736ap-7, 0x1.782651caa6547p-7, 0x1.52420b04b37bep-7,
       0x1.65a9c4dfcf8b2p-8, 0x1.1d189408314eep-6, -0x1.e6aaa8a0a04ccp-7,
       0x1.d72b2bc8155f8p-6});
  const auto& c = from_memory(kTable).c;
  const Double2 z = x_sq;
  const Double2 z2 = z * z;
  const Double2 z4 = z2 * z2;
  const Double2 z8 = z4 * z4;
  const Double2 p = ((c[0] + c[1] * z) + (c[2] + c[3] * z) * z2) +
                    ((c[4] + c[5] * z) + (c[6] + c[7] * z) * z2) * z4 +
                    (((c[8] + c[9] * z) + (c[10] + c[11] * z) * z2) + c[12] * z4) * z8;
  Double2 out = x + x * z * p;
  // z <= 1/4 is false for |x| > 1/2 (up to x_sq's rounding) and for NaN.
  simd::outside_range(z, 0.25, [&](std::size_t lane) __attribute__((always_inline)) {
    out[lane] = elementary::asin(x[lane]);
  });
  return out;
}

/// asin of every lane of x.
template <class V>
[[gnu::always_inline]] inline V arcsine(V x) {
  return arcsine(x, x * x);
}

}  // namespace quadsim
