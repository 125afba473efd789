// The logarithm, and exp, sin, cos and asin beyond the ranges of the project's own
// polynomials (exponential.hpp, sincos.hpp, arcsine.hpp), from SLEEF's deterministic
// no-FMA functions `Sleef_cinz_*_u10` (within 1 ulp). Their result for an argument
// is the same whether one, two, four or eight values are evaluated at once and
// whichever instruction set the variant uses (pure C, SSE2, AVX, AVX-512): glibc's
// libm gives no such promise (it picks FMA variants at run time), and the loop's
// bits must not depend on the machine or on how many scenarios run together
// (docs/design.md, "Elementary functions"; tests/test_elementary.cpp checks it).
// SPEC §6 bounds the agreement; SPEC §12.1 fixes only the formulas.
#pragma once

#include <sleef.h>

#include "quadsim/core/simd.hpp"

namespace quadsim::elementary {

using simd::Double2;

[[nodiscard]] inline double exp(double x) { return Sleef_cinz_expd1_u10purec(x); }
[[nodiscard]] inline double log(double x) { return Sleef_cinz_logd1_u10purec(x); }
[[nodiscard]] inline double asin(double x) { return Sleef_cinz_asind1_u10purec(x); }
/// sin x and cos x.
struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};
[[nodiscard]] inline SinCos sin_cos(double x) {
  const Sleef_double_2 r = Sleef_cinz_sincosd1_u10purec(x);
  return {r.x, r.y};
}

// Two lanes: SSE2 is x86-64's baseline, and its variant costs less a value than
// two pure-C calls (docs/design.md).
#if defined(__SSE2__)
[[nodiscard]] inline Double2 log(Double2 x) { return Sleef_cinz_logd2_u10sse2(x); }
#else
[[nodiscard]] inline Double2 log(Double2 x) { return Double2{log(x[0]), log(x[1])}; }
#endif

}  // namespace quadsim::elementary
