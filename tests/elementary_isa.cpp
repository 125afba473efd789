// Built twice (tests/CMakeLists.txt): with -mavx as evaluate_avx, and with
// -mavx512f and QUADSIM_TEST_AVX512 as evaluate_avx512; see elementary_isa.hpp.
#include <immintrin.h>
#include <sleef.h>

#include "elementary_isa.hpp"

#if defined(QUADSIM_TEST_AVX512)
#define QUADSIM_EVALUATE evaluate_avx512
#define QUADSIM_LANES 8
#define QUADSIM_VECTOR __m512d
#define QUADSIM_LOAD _mm512_loadu_pd
#define QUADSIM_STORE _mm512_storeu_pd
#define QUADSIM_SLEEF(name) Sleef_cinz_##name##d8_u10avx512fnofma
#else
#define QUADSIM_EVALUATE evaluate_avx
#define QUADSIM_LANES 4
#define QUADSIM_VECTOR __m256d
#define QUADSIM_LOAD _mm256_loadu_pd
#define QUADSIM_STORE _mm256_storeu_pd
#define QUADSIM_SLEEF(name) Sleef_cinz_##name##d4_u10avx
#endif

namespace quadsim::test {

void QUADSIM_EVALUATE(Elementary f, const double* in, double* out, std::size_t n) {
  for (std::size_t k = 0; k < n; k += QUADSIM_LANES) {
    const QUADSIM_VECTOR x = QUADSIM_LOAD(in + k);
    QUADSIM_VECTOR y = x;
    switch (f) {
      case Elementary::exp: y = QUADSIM_SLEEF(exp)(x); break;
      case Elementary::log: y = QUADSIM_SLEEF(log)(x); break;
      case Elementary::asin: y = QUADSIM_SLEEF(asin)(x); break;
      case Elementary::sin: y = QUADSIM_SLEEF(sincos)(x).x; break;
      case Elementary::cos: y = QUADSIM_SLEEF(sincos)(x).y; break;
    }
    QUADSIM_STORE(out + k, y);
  }
}

}  // namespace quadsim::test
