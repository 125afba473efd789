// sin_cos (lib/core/include/quadsim/core/sincos.hpp), the loop's sines and
// cosines: within 1 ulp of the exact value, on the path without reduction and on
// the reducing one; a lane's value does not depend on the other lanes (so that it
// is the same at any lane count); NaN, infinities and huge angles take SLEEF's
// sincos.
#include "quadsim/core/sincos.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace quadsim {
namespace {

/// |got - exact| in units of the last place of the exact value rounded to double,
/// with long double's sinl/cosl (64-bit significand) as the exact value.
double ulp_error(double got, long double exact) {
  const double rounded = static_cast<double>(exact);
  const double magnitude = std::abs(rounded);
  const double ulp = std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude;
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

struct WorstError {
  double sin = 0.0;
  double cos = 0.0;
};

WorstError worst_error(double range, int quads, unsigned seed) {
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> angle(-range, range);
  WorstError worst;
  for (int k = 0; k < quads; ++k) {
    const std::array<double, 4> x = {angle(generator), angle(generator), angle(generator),
                                     angle(generator)};
    const SinCos4 got = sin_cos(x);
    for (std::size_t i = 0; i < 4; ++i) {
      const long double exact_x = x[i];
      worst.sin = std::max(worst.sin, ulp_error(got.sin[i], sinl(exact_x)));
      worst.cos = std::max(worst.cos, ulp_error(got.cos[i], cosl(exact_x)));
    }
  }
  return worst;
}

TEST(SinCos, WithinOneUlpWithoutReduction) {
  // Every lane within pi/4: attitude mode's usual case, no reduction.
  const WorstError worst = worst_error(0.785, 100000, 1);
  EXPECT_LT(worst.sin, 1.0);
  EXPECT_LT(worst.cos, 1.0);
}

TEST(SinCos, WithinOneUlpWithReduction) {
  for (const double range : {2.0, 10.0, 1e3, 1e6}) {
    const WorstError worst = worst_error(range, 50000, 2);
    EXPECT_LT(worst.sin, 1.0) << "angles up to " << range;
    EXPECT_LT(worst.cos, 1.0) << "angles up to " << range;
  }
}

TEST(SinCos, NearMultiplesOfHalfPiStayAccurate) {
  // Where sin or cos is small the reduction's low part matters most.
  double worst = 0.0;
  for (int n = -2000; n <= 2000; ++n) {
    for (const double offset : {-1e-9, -3e-13, 0.0, 3e-13, 1e-9}) {
      const double x = n * 1.5707963267948966 + offset;
      const SinCos4 got = sin_cos({x, x, x, x});
      worst = std::max({worst, ulp_error(got.sin[0], sinl(static_cast<long double>(x))),
                        ulp_error(got.cos[0], cosl(static_cast<long double>(x)))});
    }
  }
  EXPECT_LT(worst, 1.0);
}

TEST(SinCos, ALaneDoesNotDependOnTheOthers) {
  // Whether a neighbour needs the reduction, or the library, must not move an
  // angle's result by a bit: the one-angle form is the reference.
  std::mt19937_64 generator(3);
  std::uniform_real_distribution<double> small(-0.785, 0.785), wide(-1e7, 1e7);
  const double neighbours[] = {0.1, -0.3, 40.0, -2e6, 1e300,
                               std::numeric_limits<double>::quiet_NaN()};
  for (int k = 0; k < 40000; ++k) {
    const double x = k == 0 ? -0.0 : k % 2 == 0 ? small(generator) : wide(generator);
    const elementary::SinCos alone = sin_cos(x);
    for (const double neighbour : neighbours) {
      const SinCos2 first = sin_cos(simd::Double2{x, neighbour});
      const SinCos2 second = sin_cos(simd::Double2{neighbour, x});
      const SinCos4 four = sin_cos({neighbour, neighbour, x, neighbour});
      for (const double got : {first.sin[0], second.sin[1], four.sin[2]}) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(alone.sin))
            << x << " beside " << neighbour;
      }
      for (const double got : {first.cos[0], second.cos[1], four.cos[2]}) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(alone.cos))
            << x << " beside " << neighbour;
      }
    }
  }
}

TEST(SinCos, AllLanesMeansEveryLane) {
  // sin_cos's range tests: simd::all of a comparison is true only when no lane
  // fails it, whichever lane that is (NaN fails every comparison).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(simd::all(simd::Double2{0.1, -0.2} <= 0.5));
  EXPECT_FALSE(simd::all(simd::Double2{0.1, 0.7} <= 0.5));
  EXPECT_FALSE(simd::all(simd::Double2{nan, 0.1} <= 0.5));
  for (std::size_t off = 0; off < 8; ++off) {
    simd::Lanes<8> eight = simd::broadcast<simd::Lanes<8>>(0.25);
    simd::Lanes<4> four = simd::broadcast<simd::Lanes<4>>(0.25);
    EXPECT_TRUE(simd::all(eight <= 0.5) && simd::all(four <= 0.5));
    eight[off] = off % 2 == 0 ? 0.75 : nan;
    four[off % 4] = 0.75;
    EXPECT_FALSE(simd::all(eight <= 0.5)) << off;
    EXPECT_FALSE(simd::all(four <= 0.5)) << off;
  }
}

// The range tests of sin_cos, exponential and arcsine (simd::outside_range):
// all_at_most is all(x <= bound), and the fallback runs in exactly the lanes
// that fail x <= bound, NaN among them, at every lane count.
template <class V>
void expect_outside_range_visits_the_failing_lanes() {
  constexpr std::size_t n = simd::kLaneCount<V>;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double values[] = {0.25, 0.5, 0.75, nan, -3.0, std::numeric_limits<double>::infinity()};
  for (std::size_t pattern = 0; pattern < 64; ++pattern) {
    V x = simd::broadcast<V>(0.1);
    for (std::size_t k = 0; k < n; ++k) x[k] = values[(pattern + 5 * k * pattern) % 6];
    std::size_t visited = 0;
    simd::outside_range(x, 0.5, [&](std::size_t k) { visited |= std::size_t{1} << k; });
    std::size_t failing = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!(x[k] <= 0.5)) failing |= std::size_t{1} << k;
    }
    EXPECT_EQ(visited, failing) << n << " lanes, pattern " << pattern;
    EXPECT_EQ(simd::all_at_most(x, 0.5), failing == 0) << n << " lanes, pattern " << pattern;
    EXPECT_EQ(simd::all_at_most(x, 0.5), simd::all(x <= 0.5)) << n << " lanes";
  }
}

TEST(SinCos, OutsideRangeVisitsTheFailingLanes) {
  expect_outside_range_visits_the_failing_lanes<simd::Double2>();
  expect_outside_range_visits_the_failing_lanes<simd::Lanes<4>>();
  expect_outside_range_visits_the_failing_lanes<simd::Lanes<8>>();
}

// clamp_lanes as a min and a max (the tilt's limits, simd.hpp) gives std::clamp's
// bits, NaN and signed zeros included, wherever lo <= hi.
TEST(SinCos, ClampAsMinAndMaxIsStdClamp) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double xs[] = {-inf, -2.0, -1.0, -0.6, -0.0, 0.0, 1e-300, 0.6, 1.0, 2.0, inf, nan};
  const double bounds[][2] = {{-1.0, 1.0}, {-0.6, 0.6}, {-0.0, 0.0}, {0.0, 0.0}, {-0.0, -0.0},
                              {0.5, 0.5}, {-inf, inf}, {0.0, 1.0}, {-1.0, -0.0}};
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (const auto& [lo, hi] : bounds) {
    for (std::size_t start = 0; start < std::size(xs); ++start) {
      simd::Lanes<8> x{}, lo_lanes{}, hi_lanes{};  // lanes set one by one: -0 stays -0
      for (std::size_t k = 0; k < 8; ++k) {
        x[k] = xs[(start + k) % std::size(xs)];
        lo_lanes[k] = lo;
        hi_lanes[k] = hi;
      }
      const simd::Lanes<8> got = simd::clamp_lanes(x, lo_lanes, hi_lanes);
      for (std::size_t k = 0; k < 8; ++k) {
        EXPECT_EQ(bits(got[k]), bits(std::clamp(x[k], lo, hi)))
            << x[k] << " in " << lo << ", " << hi;
      }
      const simd::Double2 pair = simd::clamp_of(simd::Double2{x[0], x[1]}, lo, hi);
      EXPECT_EQ(bits(pair[0]), bits(std::clamp(x[0], lo, hi)));
      EXPECT_EQ(bits(pair[1]), bits(std::clamp(x[1], lo, hi)));
    }
  }
}

// broadcast gives every lane the value's own bits, -0 and NaN included: a
// batch's constant must be the single run's.
template <class V>
void expect_broadcast_keeps_the_bits() {
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (const double value : {-0.0, 0.0, -1e-310, 1.5, -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()}) {
    const V lanes = simd::broadcast<V>(value);
    for (std::size_t k = 0; k < simd::kLaneCount<V>; ++k) {
      EXPECT_EQ(bits(lanes[k]), bits(value)) << value << " in lane " << k;
    }
  }
}

TEST(SinCos, BroadcastKeepsTheBits) {
  expect_broadcast_keeps_the_bits<simd::Double2>();
  expect_broadcast_keeps_the_bits<simd::Lanes<4>>();
  expect_broadcast_keeps_the_bits<simd::Lanes<8>>();
}

TEST(SinCos, ExactWhereTheValueIsExact) {
  const SinCos4 zero = sin_cos({0.0, -0.0, 1e-300, -1e-300});
  EXPECT_EQ(zero.sin[0], 0.0);
  EXPECT_EQ(zero.cos[0], 1.0);
  EXPECT_EQ(zero.sin[1], 0.0);  // of either sign
  EXPECT_EQ(zero.sin[2], 1e-300);
  EXPECT_EQ(zero.sin[3], -1e-300);
  EXPECT_EQ(zero.cos[2], 1.0);
}

TEST(SinCos, NonFiniteAndHugeAnglesTakeTheLibrary) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::array<double, 4> x = {0.3, nan, inf, 1e300};
  const SinCos4 got = sin_cos(x);
  EXPECT_LT(ulp_error(got.sin[0], sinl(0.3L)), 1.0);
  EXPECT_LT(ulp_error(got.cos[0], cosl(0.3L)), 1.0);
  EXPECT_TRUE(std::isnan(got.sin[1]) && std::isnan(got.cos[1]));
  EXPECT_TRUE(std::isnan(got.sin[2]) && std::isnan(got.cos[2]));
  EXPECT_EQ(got.sin[3], elementary::sin_cos(1e300).sin);
  EXPECT_EQ(got.cos[3], elementary::sin_cos(1e300).cos);
}

}  // namespace
}  // namespace quadsim
