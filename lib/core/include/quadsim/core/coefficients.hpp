// A polynomial's coefficients as whole vectors in memory, for sincos.hpp and
// arcsine.hpp. GCC 12 builds the constant of each `c + v` or `c * v` from its
// scalar (movsd, unpcklpd and often a spill for the next use): 26 of a single
// run's 80 instructions of arcsine() for the tilt. Read from a table of vectors
// whose address the optimiser cannot see through, each coefficient is the memory
// operand of its multiply or add. The arithmetic, and so every bit, is the same;
// only where the operand comes from changes (docs/performance.md, "Attitude mode
// with rotors"). Not for exponential.hpp: there the table cost the 8-lane tanh
// law 2 % in time, though it saved instructions.
#pragma once

#include <array>
#include <cstddef>

namespace quadsim {

/// N coefficients, each in every lane of a V (double, Double2 or a batch's lanes).
template <class V, std::size_t N>
struct alignas(sizeof(V)) CoefficientsOf {
  V c[N];
};

/// The table of `values`, each broadcast to a V.
template <class V, std::size_t N>
constexpr CoefficientsOf<V, N> coefficients(const std::array<double, N>& values) {
  CoefficientsOf<V, N> out{};
  for (std::size_t i = 0; i < N; ++i) out.c[i] = V{} + values[i];
  return out;
}

/// `table` through an address the optimiser does not know the contents of (an
/// empty asm that may change the pointer), so that it loads each entry where it is
/// used rather than rebuilding the constant.
template <class V, std::size_t N>
[[gnu::always_inline]] inline const CoefficientsOf<V, N>& from_memory(
    const CoefficientsOf<V, N>& table) {
  const CoefficientsOf<V, N>* address = &table;
  asm("" : "+r"(address));
  return *address;
}

}  // namespace quadsim
