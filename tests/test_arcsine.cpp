// arcsine (lib/core/include/quadsim/core/arcsine.hpp), attitude mode's tilt
// arcsines: within 1 ulp of the exact value on |x| <= 1/2, also when the square
// comes from a quotient as tilt_command passes it; SLEEF's asin beyond, and for NaN;
// a lane's value does not depend on the other lane; the tilt commands keep SPEC
// §5.4's formula to within rounding.
#include "quadsim/core/arcsine.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "quadsim/core/command_filter.hpp"

namespace quadsim {
namespace {

using simd::Double2;

/// |got - exact| in units of the last place of the exact value rounded to double,
/// with long double's asinl (64-bit significand) as the exact value.
double ulp_error(double got, long double exact) {
  const double magnitude = std::abs(static_cast<double>(exact));
  const double ulp = std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude;
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

TEST(Arcsine, WithinOneUlpOnTheFastPath) {
  std::mt19937_64 generator(1);
  std::uniform_real_distribution<double> argument(-0.5, 0.5);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const Double2 x{argument(generator), argument(generator)};
    const Double2 got = arcsine(x);
    for (int lane = 0; lane < 2; ++lane) {
      worst = std::max(worst, ulp_error(got[lane], asinl(static_cast<long double>(x[lane]))));
    }
  }
  EXPECT_LT(worst, 1.0);
}

TEST(Arcsine, WithinOneUlpNearTheEndsOfTheFastPath) {
  double worst = 0.0;
  for (const double centre : {0.5, 0.25, 1e-3, 1e-8}) {
    double x = centre;
    for (int k = 0; k < 2000; ++k) {
      x = std::nextafter(x, 0.0);
      const Double2 got = arcsine(Double2{x, -x});
      worst = std::max({worst, ulp_error(got[0], asinl(static_cast<long double>(x))),
                        ulp_error(got[1], asinl(-static_cast<long double>(x)))});
    }
  }
  EXPECT_LT(worst, 1.0);
  const Double2 exact = arcsine(Double2{0.0, 1e-300});
  EXPECT_EQ(exact[0], 0.0);
  EXPECT_EQ(exact[1], 1e-300);
  EXPECT_TRUE(std::signbit(arcsine(Double2{-0.0, 0.0})[0]));
}

TEST(Arcsine, WithinOneUlpWhenTheSquareComesFromAQuotient) {
  // tilt_command passes x = w / sqrt(c) with x^2 as w^2 / c.
  std::mt19937_64 generator(2);
  std::uniform_real_distribution<double> numerator(-0.35, 0.35), denominator(0.5, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double w = numerator(generator), c = denominator(generator);
    const double x = w / std::sqrt(c);
    const Double2 got = arcsine(Double2{x, x}, Double2{x * x, w * w / c});
    worst = std::max({worst, ulp_error(got[0], asinl(static_cast<long double>(x))),
                      ulp_error(got[1], asinl(static_cast<long double>(x)))});
  }
  EXPECT_LT(worst, 1.0);
}

TEST(Arcsine, WideArgumentsAndNaNTakeTheLibraryLaneByLane) {
  std::mt19937_64 generator(3);
  std::uniform_real_distribution<double> wide(0.5000001, 1.0), narrow(-0.5, 0.5);
  for (int k = 0; k < 20000; ++k) {
    const double large = k % 2 == 0 ? wide(generator) : -wide(generator);
    const double small = narrow(generator);
    const Double2 mixed = arcsine(Double2{small, large});
    EXPECT_EQ(mixed[1], elementary::asin(large)) << large;
    EXPECT_LT(ulp_error(mixed[1], asinl(static_cast<long double>(large))), 1.0) << large;
    // The small lane is the same beside a large one as beside another small one.
    ASSERT_EQ(std::bit_cast<std::uint64_t>(mixed[0]),
              std::bit_cast<std::uint64_t>(arcsine(Double2{small, 0.1})[0]))
        << small;
  }
  const Double2 ends = arcsine(Double2{1.0, -1.0});
  EXPECT_EQ(ends[0], elementary::asin(1.0));
  EXPECT_EQ(ends[1], elementary::asin(-1.0));
  EXPECT_EQ(ends[0], std::asin(1.0));  // pi/2 rounded, as glibc gives it
  const Double2 nan = arcsine(Double2{std::numeric_limits<double>::quiet_NaN(), 0.3});
  EXPECT_TRUE(std::isnan(nan[0]));
  EXPECT_LT(ulp_error(nan[1], asinl(0.3L)), 1.0);
}

TEST(Arcsine, TiltCommandsKeepTheFormulaOfSpec) {
  // SPEC §5.4 in long double: phi_c = asin(ux s - uy c), theta_c = asin((ux c + uy s) /
  // cos phi_c), each then clamped to the tilt limit.
  std::mt19937_64 generator(4);
  std::uniform_real_distribution<double> input(-0.6, 0.6), yaw(-3.2, 3.2);
  const double max_tilt = 0.6;
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double ux = input(generator), uy = input(generator), psi = yaw(generator);
    const YawRotation rotation{std::cos(psi), std::sin(psi)};
    const TiltCommand got = tilt_command(ux, uy, rotation, max_tilt);
    const long double c = rotation.cos, s = rotation.sin;
    const long double sin_phi = std::clamp<long double>(ux * s - uy * c, -1, 1);
    const long double phi = asinl(sin_phi);
    const long double sin_theta =
        std::clamp<long double>((ux * c + uy * s) / sqrtl(1 - sin_phi * sin_phi), -1, 1);
    const long double theta = asinl(sin_theta);
    const long double limit = max_tilt;
    worst = std::max({worst, static_cast<double>(fabsl(got.phi - std::clamp(phi, -limit, limit))),
                      static_cast<double>(fabsl(got.theta - std::clamp(theta, -limit, limit)))});
  }
  EXPECT_LT(worst, 1e-15);  // a few ulp of angles up to 0.6: rounding, not a formula
}

}  // namespace
}  // namespace quadsim
