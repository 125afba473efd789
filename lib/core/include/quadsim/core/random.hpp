// Random streams (SPEC §12.1), written out so that a realisation is the same with
// any compiler and standard library (std::normal_distribution is not):
//   fnv1a64(K): h = 0xcbf29ce484222325; h = (h ^ byte) * 0x100000001b3 per byte of K
//   state s = seed ^ fnv1a64(K); SplitMix64 steps; uniform() in [0, 1) from the top
//   53 bits; normal() by Box-Muller from two uniforms, the first drawn first.
// One stream per random source, named by its key (e.g. "sensors.x",
// "disturbance.z.spectrum.0"), owned by the piece that draws from it: two runs in
// one process never share draws, and two scenarios that differ only in controller
// or observer settings see the same draws (paired comparisons).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string_view>

#include "quadsim/core/elementary.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"

namespace quadsim {

/// FNV-1a, 64-bit, over the bytes of `key` (UTF-8).
constexpr std::uint64_t fnv1a64(std::string_view key) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char byte : key) {
    hash = (hash ^ static_cast<std::uint8_t>(byte)) * 0x100000001b3ULL;
  }
  return hash;
}

class RandomStream {
 public:
  /// The stream named `key` of the scenario's `seed`.
  constexpr RandomStream(std::uint64_t seed, std::string_view key) : state_(seed ^ fnv1a64(key)) {}

  /// A stream from a raw SplitMix64 state (for the generator's reference vectors).
  static constexpr RandomStream from_state(std::uint64_t state) { return RandomStream(state); }

  /// SplitMix64 (all arithmetic mod 2^64).
  constexpr std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  /// (next() >> 11) 2^-53, in [0, 1).
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// sqrt(-2 ln(1 - u1)) cos(2 pi u2), u1 drawn first (1 - u1 > 0, so the log is
  /// finite). ln and cos are elementary.hpp's and sincos.hpp's, whose values do not
  /// depend on the lane they are computed in.
  double normal() {
    const double u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * elementary::log(1.0 - u1)) * cosine(2.0 * std::numbers::pi * u2);
  }

  /// The next two normal() draws, their logarithms and cosines evaluated together:
  /// the same bits as two calls.
  simd::Double2 normals() {
    const double u1 = uniform();
    const double u2 = uniform();
    const double next_u1 = uniform();
    const double next_u2 = uniform();
    const simd::Double2 log = elementary::log(simd::Double2{1.0 - u1, 1.0 - next_u1});
    const simd::Double2 radius{std::sqrt(-2.0 * log[0]), std::sqrt(-2.0 * log[1])};
    return radius * sin_cos(2.0 * std::numbers::pi * simd::Double2{u2, next_u2}).cos;
  }

 private:
  explicit constexpr RandomStream(std::uint64_t state) : state_(state) {}
  std::uint64_t state_;
};

}  // namespace quadsim
