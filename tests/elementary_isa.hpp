// SLEEF's deterministic functions at four and eight lanes, from translation units
// built for AVX and for AVX-512F (both from elementary_isa.cpp):
// tests/test_elementary.cpp calls them only where the CPU has the instruction set.
// They hold no inline code of the standard library, so that no instruction of
// those sets reaches a function that another translation unit shares.
#pragma once

#include <cstddef>

namespace quadsim::test {

enum class Elementary { exp, log, asin, sin, cos };

/// out[k] = f(in[k]) for k < n, n a multiple of 4 (AVX) or of 8 (AVX-512F).
void evaluate_avx(Elementary f, const double* in, double* out, std::size_t n);
void evaluate_avx512(Elementary f, const double* in, double* out, std::size_t n);

/// The loop's own forms at four (AVX) and eight (AVX-512F) lanes, whose code
/// differs with the width (exponential.hpp, simd.hpp): out[k] = exponential(in[k]);
/// larger[k] = simd::max_of(a[k], b[k]), smaller[k] = simd::min_of(a[k], b[k]).
/// All inline and forced so (always_inline): nothing of them is left out of line.
void exponential_avx(const double* in, double* out, std::size_t n);
void exponential_avx512(const double* in, double* out, std::size_t n);
void extremes_avx(const double* a, const double* b, double* larger, double* smaller,
                  std::size_t n);
void extremes_avx512(const double* a, const double* b, double* larger, double* smaller,
                     std::size_t n);

}  // namespace quadsim::test
