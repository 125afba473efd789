// The loop's elementary functions give a value that depends on the argument only
// (lib/core/include/quadsim/core/elementary.hpp, docs/design.md "Elementary
// functions"): SLEEF's deterministic functions at 1, 2, 4 and 8 lanes and on every
// instruction set this CPU has (pure C, SSE2, SSE4.1, AVX, AVX-512F) give the same
// bits (any NaN for a NaN); the forms the loop calls (one value, a pair) agree with
// them; exponential (exponential.hpp) is within 1 ulp and lane by lane; fast_tanh
// is tanh to a few 1e-16; two normals drawn together are two normal() draws.
#include "quadsim/core/elementary.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "elementary_isa.hpp"
#include "quadsim/core/controller.hpp"
#include "quadsim/core/exponential.hpp"
#include "quadsim/core/random.hpp"

namespace quadsim {
namespace {

using simd::Double2;
using test::Elementary;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// 65,536 arguments over the ranges the loop and a stress of it meet, and the
/// special values, in a shuffled order (so that each vector mixes ranges).
std::vector<double> arguments(Elementary f) {
  std::mt19937_64 generator(static_cast<unsigned>(f) + 1);
  std::vector<double> out = {0.0, -0.0, kInf, -kInf, kNaN, 1e-310, -1e-310, 1.0, -1.0,
                             0.5, -0.5, 708.0, -745.0, 710.0, 1e300, -1e300};
  const auto uniform = [&](double low, double high, int count) {
    std::uniform_real_distribution<double> value(low, high);
    for (int k = 0; k < count; ++k) out.push_back(value(generator));
  };
  switch (f) {
    case Elementary::exp:
      uniform(-1.0, 1.0, 32768);
      uniform(-750.0, 720.0, 32768);
      break;
    case Elementary::log:
      uniform(0.0, 1.0, 32768);
      uniform(0.0, 1e300, 16384);
      uniform(-1.0, 0.0, 16384);
      break;
    case Elementary::asin:
      uniform(-1.0, 1.0, 49152);
      uniform(-1.5, 1.5, 16384);
      break;
    case Elementary::sin:
    case Elementary::cos:
      uniform(-4.0, 4.0, 32768);
      uniform(-1e6, 1e6, 16384);
      uniform(-1e15, 1e15, 16384);
      break;
  }
  std::shuffle(out.begin(), out.end(), generator);
  out.resize(65536);
  return out;
}

double one_lane(Elementary f, double x) {
  switch (f) {
    case Elementary::exp: return Sleef_cinz_expd1_u10purec(x);
    case Elementary::log: return Sleef_cinz_logd1_u10purec(x);
    case Elementary::asin: return Sleef_cinz_asind1_u10purec(x);
    case Elementary::sin: return Sleef_cinz_sincosd1_u10purec(x).x;
    case Elementary::cos: return Sleef_cinz_sincosd1_u10purec(x).y;
  }
  return kNaN;
}

/// Two lanes, SSE2 (kSse4: the SSE4.1 variant).
template <bool kSse4>
Double2 two_lanes(Elementary f, Double2 x) {
  switch (f) {
    case Elementary::exp: return kSse4 ? Sleef_cinz_expd2_u10sse4(x) : Sleef_cinz_expd2_u10sse2(x);
    case Elementary::log: return kSse4 ? Sleef_cinz_logd2_u10sse4(x) : Sleef_cinz_logd2_u10sse2(x);
    case Elementary::asin:
      return kSse4 ? Sleef_cinz_asind2_u10sse4(x) : Sleef_cinz_asind2_u10sse2(x);
    case Elementary::sin:
      return kSse4 ? Sleef_cinz_sincosd2_u10sse4(x).x : Sleef_cinz_sincosd2_u10sse2(x).x;
    case Elementary::cos:
      return kSse4 ? Sleef_cinz_sincosd2_u10sse4(x).y : Sleef_cinz_sincosd2_u10sse2(x).y;
  }
  return Double2{kNaN, kNaN};
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void expect_same_bits(const std::vector<double>& x, const std::vector<double>& reference,
                      const std::vector<double>& got, const char* variant) {
  // A NaN is compared as a NaN: its sign and payload are not a value (IEEE 754
  // leaves them open, and the variants differ there).
  std::size_t differ = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const bool both_nan = std::isnan(got[k]) && std::isnan(reference[k]);
    if (!both_nan && bits(got[k]) != bits(reference[k])) {
      if (differ++ < 5) {
        ADD_FAILURE() << variant << ": f(" << x[k] << ") = " << got[k] << ", one lane gives "
                      << reference[k];
      }
    }
  }
  EXPECT_EQ(differ, 0u) << variant;
}

class SleefLanes : public ::testing::TestWithParam<Elementary> {};

TEST_P(SleefLanes, EveryWidthAndInstructionSetGivesTheBitsOfOneLane) {
  const Elementary f = GetParam();
  const std::vector<double> x = arguments(f);
  std::vector<double> reference(x.size()), got(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) reference[k] = one_lane(f, x[k]);

  const auto pairs = [&](auto variant) {
    for (std::size_t k = 0; k < x.size(); k += 2) {
      const Double2 y = variant(f, Double2{x[k], x[k + 1]});
      got[k] = y[0];
      got[k + 1] = y[1];
    }
  };
  pairs(two_lanes<false>);
  expect_same_bits(x, reference, got, "2 lanes, SSE2");
  if (__builtin_cpu_supports("sse4.1")) {
    pairs(two_lanes<true>);
    expect_same_bits(x, reference, got, "2 lanes, SSE4.1");
  }
  if (__builtin_cpu_supports("avx")) {
    test::evaluate_avx(f, x.data(), got.data(), x.size());
    expect_same_bits(x, reference, got, "4 lanes, AVX");
  } else {
    GTEST_LOG_(INFO) << "no AVX on this CPU: its variant is not checked";
  }
  if (__builtin_cpu_supports("avx512f")) {
    test::evaluate_avx512(f, x.data(), got.data(), x.size());
    expect_same_bits(x, reference, got, "8 lanes, AVX-512F");
  } else {
    GTEST_LOG_(INFO) << "no AVX-512F on this CPU: its variant is not checked";
  }
}

INSTANTIATE_TEST_SUITE_P(Functions, SleefLanes,
                         ::testing::Values(Elementary::exp, Elementary::log, Elementary::asin,
                                           Elementary::sin, Elementary::cos));

TEST(Elementary, TheLoopsFormsAreSleefsOneLaneValues) {
  const std::vector<double> x = arguments(Elementary::log);
  for (std::size_t k = 0; k < x.size(); k += 2) {
    const Double2 pair = elementary::log(Double2{x[k], x[k + 1]});
    for (std::size_t lane = 0; lane < 2; ++lane) {
      const double scalar = elementary::log(x[k + lane]);
      ASSERT_EQ(bits(scalar), bits(one_lane(Elementary::log, x[k + lane]))) << x[k + lane];
      ASSERT_EQ(bits(pair[lane]), bits(scalar)) << x[k + lane];
    }
  }
  for (const Elementary f : {Elementary::exp, Elementary::asin}) {
    for (const double value : arguments(f)) {
      const double got = f == Elementary::exp ? elementary::exp(value) : elementary::asin(value);
      ASSERT_EQ(bits(got), bits(one_lane(f, value))) << value;
    }
  }
}

/// |got - exact| in units of the last place of the exact value rounded to double,
/// with long double's expl (64-bit significand) as the exact value.
double ulp_error(double got, long double exact) {
  const double magnitude = std::abs(static_cast<double>(exact));
  const double ulp = std::nextafter(magnitude, kInf) - magnitude;
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

TEST(Exponential, WithinOneUlp) {
  std::mt19937_64 generator(5);
  for (const double range : {1e-3, 1.0, 20.0, 708.0}) {
    std::uniform_real_distribution<double> argument(-range, range);
    double worst = 0.0;
    for (int k = 0; k < 200000; ++k) {
      const Double2 x{argument(generator), argument(generator)};
      const Double2 got = exponential(x);
      for (int lane = 0; lane < 2; ++lane) {
        worst = std::max(worst, ulp_error(got[lane], expl(static_cast<long double>(x[lane]))));
      }
    }
    EXPECT_LT(worst, 1.0) << "arguments up to " << range;
  }
  EXPECT_EQ(exponential(0.0), 1.0);
  EXPECT_EQ(exponential(-0.0), 1.0);
}

TEST(Exponential, ALaneDoesNotDependOnTheOtherAndTheLibraryTakesTheRest) {
  // Beyond |x| <= 708, and for NaN, a lane takes SLEEF's exp; its neighbour keeps
  // the polynomial's bits, which the one-value form gives too.
  std::mt19937_64 generator(6);
  std::uniform_real_distribution<double> argument(-708.0, 708.0);
  const double neighbours[] = {0.5, -700.0, 709.5, -745.5, 1e300, -kInf, kNaN};
  for (int k = 0; k < 20000; ++k) {
    const double x = argument(generator);
    const double alone = exponential(x);
    for (const double neighbour : neighbours) {
      ASSERT_EQ(bits(exponential(Double2{x, neighbour})[0]), bits(alone)) << x;
      ASSERT_EQ(bits(exponential(Double2{neighbour, x})[1]), bits(alone)) << x;
    }
  }
  for (const double x : {708.5, 709.7, 710.0, -708.5, -745.0, -746.0, 1e300, kInf, -kInf}) {
    EXPECT_EQ(bits(exponential(x)), bits(elementary::exp(x))) << x;
  }
  EXPECT_TRUE(std::isnan(exponential(kNaN)));
  EXPECT_EQ(exponential(710.0), kInf);
  EXPECT_EQ(exponential(-746.0), 0.0);
}

TEST(Exponential, EveryWidthGivesTheBitsOfOneValue) {
  // 8 lanes round k by vrndscalepd and scale by vscalefpd where 1, 2 and 4 lanes
  // use the shift and the exponent bits (exponential.hpp): the same bits. Besides
  // the arguments of SleefLanes: both sides of every tie k + 1/2 = x log2(e) the
  // range meets, the ends of the range and the subnormals.
  std::vector<double> x = arguments(Elementary::exp);
  constexpr double kLog2e = 0x1.71547652b82fep0;
  for (int k = -1022; k <= 1022; ++k) {
    const double tie = (k + 0.5) / kLog2e;
    for (const double near : {std::nextafter(tie, -kInf), tie, std::nextafter(tie, kInf)}) {
      x.push_back(near);
    }
  }
  for (const double end : {708.0, -708.0, 4.9e-324, -4.9e-324, 2.2e-308, -2.2e-308}) {
    x.insert(x.end(), {std::nextafter(end, -kInf), end, std::nextafter(end, kInf)});
  }
  x.resize(x.size() / 8 * 8);
  std::vector<double> reference(x.size()), got(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) reference[k] = exponential(x[k]);
  for (std::size_t k = 0; k < x.size(); k += 2) {
    const Double2 pair = exponential(Double2{x[k], x[k + 1]});
    got[k] = pair[0];
    got[k + 1] = pair[1];
  }
  expect_same_bits(x, reference, got, "2 lanes");
  if (__builtin_cpu_supports("avx")) {
    test::exponential_avx(x.data(), got.data(), x.size());
    expect_same_bits(x, reference, got, "4 lanes, AVX");
  } else {
    GTEST_LOG_(INFO) << "no AVX on this CPU: 4 lanes are not checked";
  }
  if (__builtin_cpu_supports("avx512f")) {
    test::exponential_avx512(x.data(), got.data(), x.size());
    expect_same_bits(x, reference, got, "8 lanes, AVX-512F");
  } else {
    GTEST_LOG_(INFO) << "no AVX-512F on this CPU: 8 lanes are not checked";
  }
}

TEST(Elementary, MaxAndMinOfLanesAreTheSelectsAtEveryWidth) {
  // simd::max_of (a < b) ? b : a and min_of (b < a) ? b : a: at 8 lanes a maxpd and
  // a minpd (simd.hpp), which must keep the selects' lane for NaN and signed zeros.
  const double special[] = {0.0, -0.0, 1.0, -1.0, kInf, -kInf, kNaN, -kNaN, 1e-310, 2.5};
  std::vector<double> a, b;
  for (const double p : special) {
    for (const double q : special) {
      a.push_back(p);
      b.push_back(q);
    }
  }
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  while (a.size() % 8 != 0 || a.size() < 4096) {
    a.push_back(value(generator));
    b.push_back(a.size() % 3 == 0 ? a.back() : value(generator));
  }
  std::vector<double> larger(a.size()), smaller(a.size());
  const auto check = [&](const char* variant) {
    for (std::size_t k = 0; k < a.size(); ++k) {
      // The selects' bits exactly: which operand, NaN's sign and payload included.
      ASSERT_EQ(bits(larger[k]), bits(a[k] < b[k] ? b[k] : a[k])) << variant << " " << a[k]
                                                                 << ", " << b[k];
      ASSERT_EQ(bits(smaller[k]), bits(b[k] < a[k] ? b[k] : a[k])) << variant << " " << a[k]
                                                                  << ", " << b[k];
    }
  };
  for (std::size_t k = 0; k < a.size(); ++k) {
    larger[k] = simd::max_of(a[k], b[k]);
    smaller[k] = simd::min_of(a[k], b[k]);
  }
  check("1 lane");
  for (std::size_t k = 0; k < a.size(); k += 2) {
    const Double2 x{a[k], a[k + 1]}, y{b[k], b[k + 1]};
    const Double2 high = simd::max_of(x, y), low = simd::min_of(x, y);
    larger[k] = high[0];
    larger[k + 1] = high[1];
    smaller[k] = low[0];
    smaller[k + 1] = low[1];
  }
  check("2 lanes");
  if (__builtin_cpu_supports("avx")) {
    test::extremes_avx(a.data(), b.data(), larger.data(), smaller.data(), a.size());
    check("4 lanes, AVX");
  }
  if (__builtin_cpu_supports("avx512f")) {
    test::extremes_avx512(a.data(), b.data(), larger.data(), smaller.data(), a.size());
    check("8 lanes, AVX-512F");
  } else {
    GTEST_LOG_(INFO) << "no AVX-512F on this CPU: 8 lanes are not checked";
  }
}

TEST(Elementary, FastTanhIsTanhToAFew1e16AndSaturates) {
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> argument(-25.0, 25.0);
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const Double2 x{argument(generator), argument(generator) * 0.01};
    const Double2 got = fast_tanh(x);
    for (int lane = 0; lane < 2; ++lane) {
      worst = std::max(worst, std::abs(got[lane] - std::tanh(x[lane])));
    }
  }
  EXPECT_LT(worst, 5e-16);
  const Double2 ends = fast_tanh(Double2{1000.0, -1000.0});
  EXPECT_EQ(ends[0], 1.0);
  EXPECT_EQ(ends[1], -1.0);
}

TEST(Elementary, FastTanhOfALaneDoesNotDependOnTheOther) {
  std::mt19937_64 generator(8);
  std::uniform_real_distribution<double> argument(-30.0, 30.0);
  for (int k = 0; k < 20000; ++k) {
    const double x = argument(generator);
    const double alone = fast_tanh(Double2{x, x})[0];
    ASSERT_EQ(bits(fast_tanh(Double2{x, argument(generator)})[0]), bits(alone)) << x;
    ASSERT_EQ(bits(fast_tanh(Double2{1e6 * argument(generator), x})[1]), bits(alone)) << x;
  }
}

TEST(Elementary, TwoNormalsDrawnTogetherAreTwoNormalDraws) {
  for (const std::uint64_t seed : {1ULL, 42ULL, 0xdeadbeefULL}) {
    RandomStream paired(seed, "sensors.x"), single(seed, "sensors.x");
    for (int k = 0; k < 20000; ++k) {
      const Double2 two = paired.normals();
      ASSERT_EQ(bits(two[0]), bits(single.normal())) << k;
      ASSERT_EQ(bits(two[1]), bits(single.normal())) << k;
    }
  }
}

}  // namespace
}  // namespace quadsim
