// Two doubles as one value: one SSE2 register (the baseline of x86-64) or one NEON
// register, through GCC's and Clang's vector extensions. Each operation is the
// same IEEE operation on both lanes as scalar code would do.
//
// Besides arithmetic, the loop uses it to store two results at once: a 16-byte
// load of two doubles that were stored one at a time cannot take them from the
// store buffer and waits until both stores retire (docs/performance.md,
// "Stores the way they are loaded"); the compiler makes such loads wherever it pairs two channels'
// work.
#pragma once

#include <cstring>

namespace quadsim::simd {

using Double2 = double __attribute__((vector_size(16)));

/// Stores `pair` to to[0], to[1] with one store.
[[gnu::always_inline]] inline void store(double* to, Double2 pair) {
  std::memcpy(to, &pair, sizeof pair);
}

}  // namespace quadsim::simd
