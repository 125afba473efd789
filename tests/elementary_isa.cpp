// Built twice (tests/CMakeLists.txt): with -mavx as evaluate_avx, and with
// -mavx512f and QUADSIM_TEST_AVX512 as evaluate_avx512; see elementary_isa.hpp.
#include <immintrin.h>
#include <sleef.h>

#include "elementary_isa.hpp"

#include <cstring>

#include "quadsim/core/exponential.hpp"
#include "quadsim/core/simd.hpp"

#if defined(QUADSIM_TEST_AVX512)
#define QUADSIM_EVALUATE evaluate_avx512
#define QUADSIM_EXPONENTIAL exponential_avx512
#define QUADSIM_EXTREMES extremes_avx512
#define QUADSIM_LANES 8
#define QUADSIM_VECTOR __m512d
#define QUADSIM_LOAD _mm512_loadu_pd
#define QUADSIM_STORE _mm512_storeu_pd
#define QUADSIM_SLEEF(name) Sleef_cinz_##name##d8_u10avx512fnofma
#else
#define QUADSIM_EVALUATE evaluate_avx
#define QUADSIM_EXPONENTIAL exponential_avx
#define QUADSIM_EXTREMES extremes_avx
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

namespace {  // each build's own

using Lanes = simd::Lanes<QUADSIM_LANES>;

Lanes load_lanes(const double* from) {
  Lanes out;
  std::memcpy(&out, from, sizeof out);
  return out;
}
void store_lanes(double* to, Lanes value) { std::memcpy(to, &value, sizeof value); }

}  // namespace

void QUADSIM_EXPONENTIAL(const double* in, double* out, std::size_t n) {
  for (std::size_t k = 0; k < n; k += QUADSIM_LANES) {
    store_lanes(out + k, exponential(load_lanes(in + k)));
  }
}

void QUADSIM_EXTREMES(const double* a, const double* b, double* larger, double* smaller,
                      std::size_t n) {
  for (std::size_t k = 0; k < n; k += QUADSIM_LANES) {
    const Lanes x = load_lanes(a + k), y = load_lanes(b + k);
    store_lanes(larger + k, simd::max_of(x, y));
    store_lanes(smaller + k, simd::min_of(x, y));
  }
}

}  // namespace quadsim::test
