// Signals (SPEC §4, §12.2): value and exact derivatives against closed forms and
// against central finite differences; steps, gusts and spectra; the fast
// evaluation at the stage times against the direct one; realisations that depend
// only on seed, key and the term (paired runs).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "quadsim/core/exogenous.hpp"
#include "quadsim/core/random.hpp"
#include "quadsim/core/signal.hpp"
#include "quadsim/core/simd.hpp"
#include "quadsim/core/sine_terms.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim {
namespace {

constexpr double kPi = std::numbers::pi;

/// A scenario carrying these signals at this dt, its spectra realised.
Scenario with_signals(const std::array<Signal, kChannels>& references,
                      const std::array<Signal, kChannels>& disturbances, double dt,
                      double duration = 100.0) {
  Scenario scenario;
  scenario.name = "signals";
  scenario.simulation.dt = dt;
  scenario.simulation.duration = duration;
  scenario.reference = references;
  scenario.disturbance = disturbances;
  realise_spectra(scenario);
  return scenario;
}

Signal rich_signal() {
  Signal s;
  s.offset = 0.3;
  s.slope = -0.2;
  s.sines = {{1.3, 0.5, 0.25}, {0.4, 2.0, -1.0}};
  return s;
}

TEST(Signal, ZeroSignalIsZeroEverywhere) {
  const Signal zero;
  EXPECT_TRUE(zero.is_zero());
  for (double t : {0.0, 1.0, 12.5}) {
    const SignalValue v = zero.evaluate(t);
    EXPECT_EQ(v.value, 0.0);
    EXPECT_EQ(v.rate, 0.0);
    EXPECT_EQ(v.acceleration, 0.0);
  }
}

TEST(Signal, MatchesClosedForm) {
  const Signal s = rich_signal();
  EXPECT_FALSE(s.is_zero());
  for (double t : {0.0, 0.7, 3.0, 14.9}) {
    const double a1 = 0.5 * t + 0.25, a2 = 2.0 * t - 1.0;
    const SignalValue v = s.evaluate(t);
    EXPECT_NEAR(v.value, 0.3 - 0.2 * t + 1.3 * std::sin(a1) + 0.4 * std::sin(a2), 1e-15);
    EXPECT_NEAR(v.rate, -0.2 + 1.3 * 0.5 * std::cos(a1) + 0.4 * 2.0 * std::cos(a2), 1e-15);
    EXPECT_NEAR(v.acceleration, -1.3 * 0.25 * std::sin(a1) - 0.4 * 4.0 * std::sin(a2), 1e-15);
  }
}

TEST(Signal, DerivativesMatchCentralDifferences) {
  // Central differences have O(h^2) error; with h = 1e-4 and unit-scale
  // derivatives the error is ~1e-8, far below any formula mistake (O(1)).
  const Signal s = rich_signal();
  constexpr double kH = 1e-4;
  for (double t : {0.1, 2.0, 7.3}) {
    const SignalValue v = s.evaluate(t);
    const double rate_fd = (s.value(t + kH) - s.value(t - kH)) / (2 * kH);
    const double accel_fd = (s.evaluate(t + kH).rate - s.evaluate(t - kH).rate) / (2 * kH);
    EXPECT_NEAR(v.rate, rate_fd, 1e-7);
    EXPECT_NEAR(v.acceleration, accel_fd, 1e-7);
  }
}

TEST(Signal, RampHasConstantRateAndNoAcceleration) {
  Signal ramp;
  ramp.slope = 0.5;  // the paper's z reference, 0.5 t
  const SignalValue v = ramp.evaluate(4.0);
  EXPECT_DOUBLE_EQ(v.value, 2.0);
  EXPECT_DOUBLE_EQ(v.rate, 0.5);
  EXPECT_DOUBLE_EQ(v.acceleration, 0.0);
}

TEST(ExogenousSource, PhasorsMatchDirectEvaluationOverALongRun) {
  // The phasor rotation (exogenous.hpp) must agree with Signal::evaluate at every
  // stage time of 10^6 steps, including across resynchronisations.
  constexpr double kDt = 1e-4;
  std::array<Signal, kChannels> references, disturbances;
  references[0] = rich_signal();
  references[5].slope = 0.5;
  references[3].sines = {{1.0, 1.0, 0.0}};
  disturbances[2].sines = {{1.3, 0.8, 0.1}, {0.2, 7.0, 0.0}};
  disturbances[4].offset = 0.7;
  ExogenousSource source(with_signals(references, disturbances, kDt));
  Exogenous at_step, at_mid;
  double worst = 0.0;
  const auto compare = [&](const Exogenous& exo, double t) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      const SignalValue r = references[i].evaluate(t);
      worst = std::max({worst, std::abs(exo.reference[i] - r.value),
                        std::abs(exo.reference_rate[i] - r.rate),
                        std::abs(exo.reference_acceleration[i] - r.acceleration),
                        std::abs(exo.disturbance[i] - disturbances[i].value(t))});
    }
  };
  for (long long k = 0; k < 1'000'000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    source.at_step(at_step);
    source.at_midpoint(at_mid);
    if (k % 97 == 0 || k % ExogenousSource::kResyncSteps == ExogenousSource::kResyncSteps - 1) {
      compare(at_step, t);
      compare(at_mid, t + 0.5 * kDt);
    }
    source.advance();
  }
  // The ramp reaches 50 at t = 100 s, so values are O(10): 1e-12 is ~100 ulp.
  EXPECT_LT(worst, 1e-12);
  EXPECT_DOUBLE_EQ(source.time(), 100.0);
}

TEST(ExogenousSource, SeekEvaluatesDirectly) {
  std::array<Signal, kChannels> references, disturbances;
  references[1] = rich_signal();
  ExogenousSource source(with_signals(references, disturbances, 1e-3, 20.0));
  source.seek(12345);
  Exogenous exo;
  source.at_step(exo);
  const SignalValue expected = references[1].evaluate(12.345);
  EXPECT_NEAR(exo.reference[1], expected.value, 1e-15);
  EXPECT_NEAR(exo.reference_acceleration[1], expected.acceleration, 1e-15);
}

// --- Steps and gusts (SPEC §12.2) ------------------------------------------

TEST(SignalSteps, AddTheirValueFromTheirTimeOnWithZeroDerivatives) {
  Signal s;
  s.steps = {{2.0, 0.5}, {3.0, -2.0}};
  for (const auto& [t, expected] : {std::pair{0.0, 0.0}, {1.999, 0.0}, {2.0, 0.5}, {2.5, 0.5},
                                     {3.0, -1.5}, {10.0, -1.5}}) {
    const SignalValue v = s.evaluate(t);
    EXPECT_EQ(v.value, expected) << "t = " << t;
    EXPECT_EQ(v.rate, 0.0);
    EXPECT_EQ(v.acceleration, 0.0);
  }
}

TEST(SignalGusts, OneMinusCosineWithExactDerivativesBothEndsIncluded) {
  constexpr double kStart = 1.5, kLength = 0.8, kAmplitude = 2.5;
  Signal s;
  s.gusts = {{kStart, kLength, kAmplitude}};
  const auto expected = [&](double t) {
    const double a = 2.0 * kPi * (t - kStart) / kLength;
    return SignalValue{0.5 * kAmplitude * (1.0 - std::cos(a)),
                       kAmplitude * kPi / kLength * std::sin(a),
                       2.0 * kAmplitude * kPi * kPi / (kLength * kLength) * std::cos(a)};
  };
  for (double t : {kStart, 1.6, 1.9, 2.2, kStart + kLength}) {
    const SignalValue v = s.evaluate(t), e = expected(t);
    EXPECT_NEAR(v.value, e.value, 1e-14) << "t = " << t;
    EXPECT_NEAR(v.rate, e.rate, 1e-13) << "t = " << t;
    EXPECT_NEAR(v.acceleration, e.acceleration, 1e-12) << "t = " << t;
  }
  // Both ends belong to the gust: the acceleration is 2 A pi^2 / L^2 there, not 0.
  const double end_acceleration = 2.0 * kAmplitude * kPi * kPi / (kLength * kLength);
  EXPECT_EQ(s.evaluate(kStart).value, 0.0);
  EXPECT_EQ(s.evaluate(kStart).rate, 0.0);
  EXPECT_DOUBLE_EQ(s.evaluate(kStart).acceleration, end_acceleration);
  EXPECT_NEAR(s.evaluate(kStart + kLength).acceleration, end_acceleration, 1e-12);
  EXPECT_DOUBLE_EQ(s.evaluate(kStart + 0.5 * kLength).value, kAmplitude);
  // Outside: nothing.
  for (double t : {0.0, std::nextafter(kStart, 0.0), std::nextafter(kStart + kLength, 10.0), 5.0}) {
    const SignalValue v = s.evaluate(t);
    EXPECT_EQ(v.value, 0.0);
    EXPECT_EQ(v.rate, 0.0);
    EXPECT_EQ(v.acceleration, 0.0);
  }
  // Interior derivatives against central differences (O(h^2) ~ 1e-7).
  constexpr double kH = 1e-5;
  for (double t : {1.55, 1.9, 2.25}) {
    EXPECT_NEAR(s.evaluate(t).rate, (s.value(t + kH) - s.value(t - kH)) / (2 * kH), 1e-6);
    EXPECT_NEAR(s.evaluate(t).acceleration,
                (s.evaluate(t + kH).rate - s.evaluate(t - kH).rate) / (2 * kH), 1e-5);
  }
}

// --- Spectrum shapes and realisations (SPEC §12.2) ---------------------------

SpectrumTerm dryden(SpectrumShape shape) {
  SpectrumTerm term;
  term.shape = shape;
  term.rms = 1.5;       // [m/s]
  term.length = 200.0;  // [m]
  term.airspeed = 10.0;  // [m/s]
  term.band = {0.0, 20.0};
  term.components = 4096;
  term.gain = 0.3;
  return term;
}

/// gain^2 times the integral of S over the band, in closed form (x = L w / V):
/// S_u: sigma^2 (2/pi) atan x;  S_v = S_w: sigma^2 (1/pi) (2 atan x - x / (1 + x^2)).
double band_variance(const SpectrumTerm& term) {
  const auto primitive = [&](double omega) {
    const double x = term.length * omega / term.airspeed;
    const double sigma_sq = term.rms * term.rms;
    if (term.shape == SpectrumShape::dryden_u) return sigma_sq * 2.0 / kPi * std::atan(x);
    return sigma_sq / kPi * (2.0 * std::atan(x) - x / (1.0 + x * x));
  };
  return term.gain * term.gain * (primitive(term.band[1]) - primitive(term.band[0]));
}

SpectrumTerm flat_term(std::array<double, 2> band, int components, double level, double gain) {
  SpectrumTerm term;
  term.band = band;
  term.components = components;
  term.level = level;
  term.gain = gain;
  return term;
}

double realised_variance(const SpectrumTerm& term) {
  double sum = 0.0;
  for (double a : spectrum_amplitudes(term)) sum += a * a / 2.0;
  return sum;
}

TEST(Spectrum, FlatVarianceIsExactlyTheLevelTimesTheBand) {
  SpectrumTerm term = flat_term({2.0, 50.0}, 300, 0.04, 2.0);
  // sum a_k^2 / 2 = gain^2 N S0 dw = gain^2 S0 (w_hi - w_lo), to rounding.
  EXPECT_NEAR(realised_variance(term), 4.0 * 0.04 * 48.0, 1e-13);
  term.flat_by_rms = true;
  term.rms = 0.7;
  EXPECT_NEAR(realised_variance(term), 4.0 * 0.49, 1e-13);
  EXPECT_DOUBLE_EQ(spectral_density(term, 10.0), 0.49 / 48.0);
}

TEST(Spectrum, DrydenVarianceMatchesTheClosedFormIntegral) {
  // The midpoint rule's relative error is ~(dw L / V)^2 S''/S / 24: with dw L / V
  // = 0.1 it is below 1e-3, which a wrong factor (2, pi, the 3 in S_v) exceeds by far.
  for (SpectrumShape shape : {SpectrumShape::dryden_u, SpectrumShape::dryden_v,
                              SpectrumShape::dryden_w}) {
    const SpectrumTerm term = dryden(shape);
    const double expected = band_variance(term);
    SCOPED_TRACE(std::string(name_of(kSpectrumShapeNames, shape)));
    EXPECT_NEAR(realised_variance(term), expected, 1e-3 * expected);
  }
  // Over [0, infinity) each form integrates to sigma^2 (SPEC §12.2): the closed
  // form at a very wide band comes within 1 %.
  SpectrumTerm wide = dryden(SpectrumShape::dryden_w);
  wide.band = {0.0, 1e4};
  wide.gain = 1.0;
  EXPECT_NEAR(band_variance(wide), wide.rms * wide.rms, 0.01 * wide.rms * wide.rms);
}

TEST(Spectrum, DrydenDensitiesAtZeroFrequency) {
  const SpectrumTerm u = dryden(SpectrumShape::dryden_u), v = dryden(SpectrumShape::dryden_v);
  EXPECT_DOUBLE_EQ(spectral_density(u, 0.0), 1.5 * 1.5 * 2.0 * 200.0 / (kPi * 10.0));
  EXPECT_DOUBLE_EQ(spectral_density(v, 0.0), 1.5 * 1.5 * 200.0 / (kPi * 10.0));
  // S_v at x = 1: sigma^2 L/(pi V) (1 + 3) / 4 = sigma^2 L / (pi V).
  EXPECT_DOUBLE_EQ(spectral_density(v, 10.0 / 200.0), 1.5 * 1.5 * 200.0 / (kPi * 10.0));
}

TEST(Spectrum, TableIsLinearInOmegaAndZeroOutside) {
  SpectrumTerm term;
  term.shape = SpectrumShape::table;
  term.points = {{1.0, 2.0}, {3.0, 6.0}, {4.0, 0.0}};
  EXPECT_EQ(spectral_density(term, 0.5), 0.0);
  EXPECT_EQ(spectral_density(term, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(spectral_density(term, 2.0), 4.0);
  EXPECT_EQ(spectral_density(term, 3.0), 6.0);  // [3, 4) starts at 6
  EXPECT_DOUBLE_EQ(spectral_density(term, 3.5), 3.0);
  EXPECT_EQ(spectral_density(term, 4.0), 0.0);  // the last segment is closed
  EXPECT_EQ(spectral_density(term, 4.5), 0.0);
}

TEST(Spectrum, RealisationFollowsSpecOrderAndDependsOnlyOnSeedKeyAndTerm) {
  const SpectrumTerm term = flat_term({1.0, 9.0}, 4, 0.5, 3.0);
  const SpectrumRealisation r = realise(term, 42, "disturbance.x.spectrum.0");
  RandomStream stream(42, "disturbance.x.spectrum.0");
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.omega[k], 1.0 + (static_cast<double>(k) + 0.5) * 2.0);
    EXPECT_EQ(r.amplitude[k], 3.0 * std::sqrt(2.0 * 0.5 * 2.0));
    EXPECT_EQ(r.phase[k], 2.0 * kPi * stream.uniform());  // k = 0, 1, ... in order
  }
  EXPECT_EQ(realise(term, 42, "disturbance.x.spectrum.0").phase, r.phase);
  EXPECT_NE(realise(term, 43, "disturbance.x.spectrum.0").phase, r.phase);
  EXPECT_NE(realise(term, 42, "disturbance.y.spectrum.0").phase, r.phase);
}

TEST(Spectrum, AllGivesEveryChannelItsOwnKeyAndRealisation) {
  const Scenario s = io::load_scenario_string(
      "name: all\nseed: 7\nsimulation: {duration: 10}\n"
      "disturbance: {all: {spectrum: [{shape: flat, level: 1, band: [0, 5], components: 16}]}}\n",
      "all.yaml");
  for (std::size_t i = 0; i < kChannels; ++i) {
    const SpectrumRealisation& r = s.disturbance[i].spectra.at(0).realisation;
    EXPECT_EQ(r.key, fmt::format("disturbance.{}.spectrum.0", kChannelNames[i]));
    EXPECT_EQ(r.seed, 7u);
    if (i > 0) {
      EXPECT_NE(r.phase, s.disturbance[0].spectra[0].realisation.phase);
    }
  }
}

// --- The fast evaluation of spectra (exogenous.hpp) --------------------------

TEST(ExogenousSource, SpectrumPhasorsMatchDirectEvaluationOverALongRun) {
  // 10^6 steps (blocks of 78 and 46 steps): at every compared stage time the
  // transformed values stay within 1e-12 of sum |a_k| (sum |a_k w_k|,
  // sum |a_k w_k^2| for the derivatives) of Signal::evaluate, at every place in
  // a block (31 is prime to both block lengths); Signal::evaluate's own
  // rounding of w_k t + p_k (t up to 100 s) is of that order.
  constexpr double kDt = 1e-4;
  std::array<Signal, kChannels> references, disturbances;
  // 2 pi / dw = 10.5 s: a 100 s scenario would need >= 955 components.
  const SpectrumTerm flat = flat_term({0.0, 60.0}, 100, 0.02, 1.0);
  disturbances[3].spectra = {flat};
  disturbances[5].sines = {{0.4, 2.0, 0.3}};
  disturbances[5].spectra = {dryden(SpectrumShape::dryden_w)};
  disturbances[5].spectra[0].components = 37;  // not a multiple of the SIMD lanes
  references[4].spectra = {flat};
  references[4].spectra[0].band = {0.0, 3.0};
  const Scenario scenario = with_signals(references, disturbances, kDt);
  ExogenousSource source(scenario);
  const auto scale = [&](const Signal& s, int power) {
    double sum = 0.0;
    for (const SpectrumTerm& term : s.spectra) {
      const SpectrumRealisation& r = term.realisation;
      for (std::size_t k = 0; k < r.omega.size(); ++k) {
        sum += std::abs(r.amplitude[k]) * std::pow(r.omega[k], power);
      }
    }
    for (const SineTerm& sine : s.sines) {
      sum += std::abs(sine.amplitude) * std::pow(sine.omega, power);
    }
    return sum;
  };
  double worst = 0.0;  // relative to the scale
  const auto compare = [&](const Exogenous& exo, double t) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      const SignalValue r = scenario.reference[i].evaluate(t);
      const Signal& d = scenario.disturbance[i];
      if (!scenario.reference[i].spectra.empty()) {
        const Signal& ref = scenario.reference[i];
        worst = std::max(
            {worst, std::abs(exo.reference[i] - r.value) / scale(ref, 0),
             std::abs(exo.reference_rate[i] - r.rate) / scale(ref, 1),
             std::abs(exo.reference_acceleration[i] - r.acceleration) / scale(ref, 2)});
      }
      if (!d.spectra.empty()) {
        worst = std::max(worst, std::abs(exo.disturbance[i] - d.value(t)) / scale(d, 0));
      }
    }
  };
  Exogenous at_step, at_mid;
  for (long long k = 0; k < 1'000'000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    source.at_step(at_step);
    source.at_midpoint(at_mid);
    if (k % 31 == 0) {
      compare(at_step, t);
      compare(at_mid, t + 0.5 * kDt);
    }
    source.advance();
  }
  EXPECT_LT(worst, 1e-12);
  std::printf("worst |fast - direct| / sum|a_k w_k^p| over 1e6 steps: %.3g\n", worst);
}

/// The largest |fast - exact| / rms over the compared stage times of a
/// disturbance spectrum on x and a reference spectrum on y (value, rate and
/// acceleration each against its own rms), exact = SPEC §12.2's sum in long
/// double at t = k dt (k dt/2 for a midpoint).
double worst_against_long_double(double duration, const SpectrumTerm& term, long long every) {
  constexpr double kDt = 1e-4;
  std::array<Signal, kChannels> references, disturbances;
  disturbances[3].spectra = {term};
  references[4].spectra = {term};
  Scenario scenario = with_signals(references, disturbances, kDt);
  scenario.simulation.duration = duration;
  realise_spectra(scenario);
  ExogenousSource source(scenario);
  // value, rate, acceleration of the reference; value of the disturbance
  std::array<std::vector<long double>, 4> exact;
  std::array<std::vector<double>, 4> fast;
  const auto sum = [](const Signal& s, long double t, int power) {
    const SpectrumRealisation& r = s.spectra[0].realisation;
    long double total = 0.0L;
    for (std::size_t k = 0; k < r.omega.size(); ++k) {
      const long double w = r.omega[k], x = w * t + static_cast<long double>(r.phase[k]);
      const long double a = r.amplitude[k];
      total += power == 0 ? a * std::sin(x) : power == 1 ? a * w * std::cos(x) : -a * w * w * std::sin(x);
    }
    return total;
  };
  const auto steps = static_cast<long long>(std::llround(duration / kDt));
  Exogenous at_step, at_mid;
  for (long long k = 0; k < steps; ++k) {
    if (k % every == 0 || k == steps - 1) {
      source.at_step(at_step);
      source.at_midpoint(at_mid);
      for (int half = 0; half < 2; ++half) {
        const Exogenous& got = half == 0 ? at_step : at_mid;
        const long double t =
            static_cast<long double>(2 * k + half) * (static_cast<long double>(kDt) / 2.0L);
        for (int p = 0; p < 3; ++p) exact[p].push_back(sum(scenario.reference[4], t, p));
        exact[3].push_back(sum(scenario.disturbance[3], t, 0));
        fast[0].push_back(got.reference[4]);
        fast[1].push_back(got.reference_rate[4]);
        fast[2].push_back(got.reference_acceleration[4]);
        fast[3].push_back(got.disturbance[3]);
      }
    }
    source.advance();
  }
  double worst = 0.0;
  for (std::size_t p = 0; p < 4; ++p) {
    long double square = 0.0L, error = 0.0L;
    for (std::size_t i = 0; i < exact[p].size(); ++i) {
      square += exact[p][i] * exact[p][i];
      error = std::max(error, std::abs(fast[p][i] - exact[p][i]));
    }
    worst = std::max(worst, static_cast<double>(
                                error / std::sqrt(square / static_cast<long double>(exact[p].size()))));
  }
  return worst;
}

TEST(ExogenousSource, SpectraStayWithinTinyErrorsOfTheExactSumOverLongRunsAndWideBands) {
  // GIVEN 1000 s at dt = 1e-4 (2 pi / dw = 1029 s), and the widest band below
  // pi / dt for 1 s (8192 components, 2 pi / dw = 1.64 s)
  // WHEN the fast values are compared at steps and midpoints across the blocks
  // THEN they stay within 1e-11 of each signal's rms of the exact sum
  const double long_run = worst_against_long_double(1000.0, flat_term({0.0, 25.0}, 4096, 1e-3, 1.0), 33331);
  const double wide = worst_against_long_double(1.0, flat_term({0.0, 31415.0}, 8192, 1e-9, 1.0), 97);
  std::printf("worst |fast - exact| / rms: 1000 s %.3g, widest band %.3g\n", long_run, wide);
  EXPECT_LT(long_run, 1e-11);
  EXPECT_LT(wide, 1e-11);
}

TEST(SpectrumKernel, OneTwiddleTableGivesEveryLengthTheBitsOfItsOwn) {
  // GIVEN the stages' twiddles extended to 64, to the longest transform, then
  // to 128 (which leaves them)
  // WHEN their first L - 1 entries are read as a transform of length L
  // THEN each stage's table holds the bits of e^{-2 pi i m / L}, m = j L / (2 half)
  const std::size_t longest = spectrum_kernel::transform_length(kMaxSpectrumComponents);
  std::vector<double> re, im;
  for (std::size_t length : {std::size_t{64}, longest, std::size_t{128}}) {
    spectrum_kernel::extend_twiddles(length, re, im);
  }
  ASSERT_EQ(re.size(), longest - 1);
  ASSERT_EQ(im.size(), longest - 1);
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  for (std::size_t length = 2; length <= longest; length *= 2) {
    std::size_t mismatches = 0;
    for (std::size_t half = 1; half < length; half *= 2) {
      for (std::size_t j = 0; j < half; ++j) {
        const std::size_t m = j * (length / (2 * half));
        const auto w = sin_cos(-6.283185307179586 * static_cast<double>(m) /
                               static_cast<double>(length));
        mismatches += bits(re[half - 1 + j]) != bits(w.cos) || bits(im[half - 1 + j]) != bits(w.sin);
      }
    }
    EXPECT_EQ(mismatches, 0U) << "length " << length;
  }
}

TEST(ExogenousSource, ATermGetsTheBitsItGetsAloneBesideLongerTransforms) {
  // GIVEN a 20-component spectrum on disturbance z (L = 64), alone, or after a
  // 1024-component one on x (L = 2048) whose twiddles it then shares
  // WHEN both run 3000 steps (136 of z's 22-step blocks)
  // THEN z's values at every step and midpoint have the same bits
  std::array<Signal, kChannels> references, alone, beside;
  alone[2].spectra = {flat_term({0.0, 40.0}, 20, 0.02, 1.0)};
  beside = alone;
  beside[0].spectra = {flat_term({0.0, 60.0}, 1024, 0.02, 1.0)};
  ExogenousSource a(with_signals(references, alone, 1e-3));
  ExogenousSource b(with_signals(references, beside, 1e-3));
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  Exogenous step_a, mid_a, step_b, mid_b;
  std::size_t mismatches = 0;
  for (int k = 0; k < 3000; ++k) {
    a.at_step(step_a);
    a.at_midpoint(mid_a);
    b.at_step(step_b);
    b.at_midpoint(mid_b);
    mismatches += bits(step_a.disturbance[2]) != bits(step_b.disturbance[2]) ||
                  bits(mid_a.disturbance[2]) != bits(mid_b.disturbance[2]);
    a.advance();
    b.advance();
  }
  EXPECT_EQ(mismatches, 0U);
  EXPECT_NE(step_a.disturbance[2], 0.0);
  EXPECT_NE(step_b.disturbance[0], 0.0);
}

TEST(ExogenousSource, StepGivesTheBitsOfMidpointAdvanceAndStep) {
  // step() is at_midpoint, advance and at_step in one pass over the sines: the
  // same bits, across resyncs and spectrum blocks, with steps and gusts on top.
  constexpr double kDt = 1e-3;
  std::array<Signal, kChannels> references, disturbances;
  references[0] = rich_signal();
  references[2].sines = {{-0.5, 3.0, 0.0}};  // a negative amplitude
  references[4].spectra = {flat_term({0.0, 3.0}, 40, 0.02, 1.0)};
  references[5].slope = 0.5;
  disturbances[1].sines = {{1.3, 0.8, 0.1}, {0.2, 7.0, 0.0}};
  disturbances[1].steps = {{0.4, 0.5}};
  disturbances[3].gusts = {{0.2, 0.3, 1.5}};
  disturbances[3].spectra = {flat_term({0.0, 60.0}, 24, 0.02, 1.0)};
  Scenario scenario = with_signals(references, disturbances, kDt);
  realise_spectra(scenario);
  ExogenousSource fused(scenario), apart(scenario);
  Exogenous mid, next, mid_apart, next_apart;
  const auto same_bits = [](const Exogenous& a, const Exogenous& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
  };
  for (long long k = 0; k < 3 * ExogenousSource::kResyncSteps + 5; ++k) {
    fused.step(mid, next);
    apart.at_midpoint(mid_apart);
    apart.advance();
    apart.at_step(next_apart);
    ASSERT_TRUE(same_bits(mid, mid_apart)) << "midpoint of step " << k;
    ASSERT_TRUE(same_bits(next, next_apart)) << "step " << k + 1;
  }
  EXPECT_EQ(fused.time(), apart.time());
}

TEST(SineTerms, LanesStepGivesEachLaneTheBitsOfItsOwnStep) {
  // A batch's sines (one structure, each lane its own numbers) step channel by
  // channel, each channel's terms after the channel's before: channels with no,
  // one and two terms, the first and the last without any, give every lane the
  // bits of its single run's step, phasors included.
  using L = simd::Lanes<2>;
  constexpr double kDt = 1e-3;
  std::vector<ExogenousSource> sources;
  for (double scale : {1.0, 0.7}) {
    std::array<Signal, kChannels> references, disturbances;
    references[1].sines = {{0.4 * scale, 2.0, 0.3}, {-0.1, 5.0 * scale, 0.0}};
    references[2].offset = 0.2 * scale;
    references[3].sines = {{1.0, 1.0 * scale, 1.5}};
    references[4].slope = 0.5 * scale;
    disturbances[0].sines = {{1.3 * scale, 0.6, 0.0}};
    disturbances[2].sines = {{0.2, 3.0, scale}, {0.5, 0.9 * scale, 0.0}};
    disturbances[4].offset = -0.1 * scale;
    disturbances[4].sines = {{0.3, 4.0 * scale, 0.2}};
    sources.emplace_back(with_signals(references, disturbances, kDt));
  }
  std::vector<SineTermsOf<double>> singles;
  for (const ExogenousSource& source : sources) singles.push_back(source.sines());
  SineTermsOf<L> lanes = SineTermsOf<L>::gather(
      [&](std::size_t k) -> const SineTermsOf<double>& { return singles[k]; });
  ExogenousOf<L> mid, next;
  Exogenous one_mid, one_next;
  for (long long k = 0; k < 50; ++k) {
    const double t_mid = static_cast<double>(k) * kDt + 0.5 * kDt;
    const double t_next = static_cast<double>(k + 1) * kDt;
    lanes.step(t_mid, t_next, mid, next);
    for (std::size_t lane = 0; lane < singles.size(); ++lane) {
      singles[lane].step(t_mid, t_next, one_mid, one_next);
      for (std::size_t i = 0; i < kChannels; ++i) {
        for (const auto& [batch, one] :
             {std::pair{&mid, &one_mid}, std::pair{&next, &one_next}}) {
          const std::string at = fmt::format("step {} lane {} channel {}", k, lane, i);
          ASSERT_EQ(std::bit_cast<std::uint64_t>(batch->reference[i][lane]),
                    std::bit_cast<std::uint64_t>(one->reference[i])) << at;
          ASSERT_EQ(std::bit_cast<std::uint64_t>(batch->reference_rate[i][lane]),
                    std::bit_cast<std::uint64_t>(one->reference_rate[i])) << at;
          ASSERT_EQ(std::bit_cast<std::uint64_t>(batch->reference_acceleration[i][lane]),
                    std::bit_cast<std::uint64_t>(one->reference_acceleration[i])) << at;
          ASSERT_EQ(std::bit_cast<std::uint64_t>(batch->disturbance[i][lane]),
                    std::bit_cast<std::uint64_t>(one->disturbance[i])) << at;
        }
      }
    }
  }
  // Every term's value reached its channel: the sines moved the signals.
  EXPECT_NE(one_next.reference[1], 0.0);
  EXPECT_NE(one_next.reference[3], 0.0);
  EXPECT_NE(one_next.disturbance[0], 0.0);
  EXPECT_NE(one_next.disturbance[2], 0.0);
  EXPECT_EQ(one_next.reference[0], 0.0);
  EXPECT_EQ(one_next.disturbance[5], 0.0);
}

template <class V>
void expect_packed_sines_give_one_scenarios_bits() {
  // One scenario's sines with the channels side by side (a batch whose lanes
  // share them): channels with no, one and three terms, a channel of -0 offset
  // and slope (its line is -0, which only the neutral terms keep), across
  // resyncs: step, at (midpoint and not) and advance give the single run's bits.
  constexpr double kDt = 1e-3;
  std::array<Signal, kChannels> references, disturbances;
  references[0].offset = -0.0;
  references[0].slope = -0.0;
  references[1].sines = {{0.4, 2.0, 0.3}, {-0.1, 5.0, 0.0}, {0.05, 11.0, -0.4}};
  references[2].offset = 0.2;
  references[3].sines = {{1.0, 1.0, 1.5}};
  references[5].slope = 0.5;
  references[5].sines = {{0.3, 0.7, 0.0}};
  disturbances[0].sines = {{1.3, 0.6, 0.0}};
  disturbances[2].sines = {{0.2, 3.0, 1.0}, {0.5, 0.9, 0.0}};
  disturbances[3].offset = -0.0;
  disturbances[3].slope = -0.0;
  disturbances[4].offset = -0.1;
  disturbances[4].sines = {{0.3, 4.0, 0.2}};
  const ExogenousSource source(with_signals(references, disturbances, kDt));
  SineTermsOf<double> single = source.sines();
  PackedSinesOf<V> packed(single);
  typename PackedSinesOf<V>::Signals mid, next;
  Exogenous one_mid, one_next;
  const auto expect_same = [](const typename PackedSinesOf<V>::Signals& packed_signals,
                              const Exogenous& one, const std::string& at) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(packed_signals.reference[i]),
                std::bit_cast<std::uint64_t>(one.reference[i])) << at << " channel " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(packed_signals.reference_rate[i]),
                std::bit_cast<std::uint64_t>(one.reference_rate[i])) << at << " channel " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(packed_signals.reference_acceleration[i]),
                std::bit_cast<std::uint64_t>(one.reference_acceleration[i]))
          << at << " channel " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(packed_signals.disturbance[i]),
                std::bit_cast<std::uint64_t>(one.disturbance[i])) << at << " channel " << i;
    }
  };
  const long long steps = 2 * ExogenousSource::kResyncSteps + 7;
  for (long long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const double t_mid = t + 0.5 * kDt;
    const double t_next = static_cast<double>(k + 1) * kDt;
    const std::string at = fmt::format("{} lanes, step {}", PackedSinesOf<V>::kWidth, k);
    if ((k + 1) % ExogenousSource::kResyncSteps == 0) {  // the loop's resync step
      packed.at(true, t_mid, mid);
      single.at(true, t_mid, one_mid);
      packed.resync(t_next);
      single.resync(t_next);
      packed.at(false, t_next, next);
      single.at(false, t_next, one_next);
    } else if (k % 3 == 0) {  // the Euler loop's: advance, then the signals at t_{k+1}
      packed.advance();
      single.advance();
      packed.at(false, t_next, next);
      single.at(false, t_next, one_next);
      packed.at(true, t_mid, mid);  // the midpoint of the phasors' new step
      single.at(true, t_mid, one_mid);
    } else {
      packed.step(t_mid, t_next, mid, next);
      single.step(t_mid, t_next, one_mid, one_next);
    }
    expect_same(mid, one_mid, at + " midpoint");
    expect_same(next, one_next, at);
  }
  // The terms moved their signals; the -0 lines stayed -0.
  EXPECT_NE(one_next.reference[1], 0.0);
  EXPECT_NE(one_next.disturbance[2], 0.0);
  EXPECT_TRUE(std::signbit(one_next.reference[0]) && one_next.reference[0] == 0.0);
  EXPECT_TRUE(std::signbit(one_next.disturbance[3]) && one_next.disturbance[3] == 0.0);
}

TEST(PackedSines, EveryWidthGivesTheBitsOfTheScenariosOwnSines) {
  expect_packed_sines_give_one_scenarios_bits<simd::Lanes<2>>();
  expect_packed_sines_give_one_scenarios_bits<simd::Lanes<4>>();
  expect_packed_sines_give_one_scenarios_bits<simd::Lanes<8>>();
}

TEST(ExogenousSource, RefusesUnrealisedSpectra) {
  Scenario scenario;
  scenario.disturbance[0].spectra.emplace_back().band = {0.0, 1.0};
  EXPECT_THROW(ExogenousSource{scenario}, std::logic_error);
  realise_spectra(scenario);
  EXPECT_NO_THROW(ExogenousSource{scenario});
  scenario.seed = 2;  // stale realisation
  EXPECT_THROW(ExogenousSource{scenario}, std::logic_error);
}

// --- Whole runs: determinism and paired comparisons (SPEC §12.1) ------------

struct DisturbanceRecorder final : Recorder {
  std::vector<double> disturbance, state;
  void record(const Sample& sample) override {
    disturbance.insert(disturbance.end(), sample.disturbance.begin(), sample.disturbance.end());
    state.insert(state.end(), sample.state.begin(), sample.state.end());
  }
};

std::string dryden_helix() {
  return std::string(QUADSIM_SOURCE_DIR) + "/configs/beyond/dryden_helix.yaml";
}

/// The run of configs/beyond/dryden_helix.yaml, 3 s, with these overrides.
std::pair<RunResult, DisturbanceRecorder> run_helix(std::vector<io::Override> overrides) {
  overrides.push_back({"simulation.duration", "3"});
  const Scenario scenario = io::load_scenario_file(dryden_helix(), overrides);
  RunOptions options;
  options.every = 7;
  DisturbanceRecorder recorder;
  RunResult result = simulate(scenario, options, &recorder);
  EXPECT_EQ(result.status, RunStatus::completed) << result.status_detail;
  return {std::move(result), std::move(recorder)};
}

double first_ise(const RunResult& r) { return r.metrics.tracking[3].ISE; }

TEST(RandomRuns, SameSeedIsBitIdenticalAnotherSeedDiffers) {
  const auto [a, rec_a] = run_helix({});
  const auto [b, rec_b] = run_helix({});
  const auto [c, rec_c] = run_helix({{"seed", "2"}});
  EXPECT_EQ(rec_a.disturbance, rec_b.disturbance);
  EXPECT_EQ(rec_a.state, rec_b.state);
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_EQ(a.metrics.tracking[i].ISE, b.metrics.tracking[i].ISE);
    EXPECT_EQ(a.metrics.disturbance[i].RMSE, b.metrics.disturbance[i].RMSE);
  }
  EXPECT_NE(rec_a.disturbance, rec_c.disturbance);
  EXPECT_NE(first_ise(a), first_ise(c));
}

TEST(RandomRuns, ControllerSettingsDoNotChangeTheDisturbance) {
  // Paired: other gains and switching move the vehicle, never the draws.
  const auto [a, rec_a] = run_helix({});
  const auto [b, rec_b] =
      run_helix({{"controller.k1", "2.5"}, {"controller.switching", "tanh"},
                 {"observer.lambda", "20"}});
  EXPECT_EQ(rec_a.disturbance, rec_b.disturbance);  // bit for bit
  EXPECT_NE(rec_a.state, rec_b.state);
  EXPECT_NE(first_ise(a), first_ise(b));
}

// --- The YAML form (lib/scenario) -------------------------------------------

TEST(SignalYaml, EveryNewKeySurvivesTheResolvedYaml) {
  const std::string yaml =
      "name: terms\nseed: 99\nsimulation: {duration: 10}\n"
      "reference:\n"
      "  x: {steps: [{time: 1, value: 0.5}], gusts: [{start: 2, length: 0.5, amplitude: 0.1}]}\n"
      "disturbance:\n"
      "  all: {spectrum: [{shape: dryden_u, rms: 1, length: 30, airspeed: 5, band: [0, 40],"
      " components: 512, gain: 0.25}]}\n"
      "  z: {spectrum: [{shape: flat, level: 0.01, band: [1, 30]},"
      " {shape: flat, rms: 0.2, band: [0, 20], components: 64},"
      " {shape: table, points: [[0, 1], [5, 0.5], [10, 0]], band: [0, 10], gain: -2}]}\n";
  const Scenario s = io::load_scenario_string(yaml, "terms.yaml");
  const std::string resolved = io::to_yaml(s);
  SCOPED_TRACE(resolved);
  const Scenario again = io::load_scenario_string(resolved, "resolved");
  EXPECT_EQ(io::to_yaml(again), resolved);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const Signal& a = s.disturbance[i];
    const Signal& b = again.disturbance[i];
    ASSERT_EQ(a.spectra.size(), b.spectra.size());
    for (std::size_t j = 0; j < a.spectra.size(); ++j) {
      EXPECT_EQ(a.spectra[j].shape, b.spectra[j].shape);
      EXPECT_EQ(a.spectra[j].band, b.spectra[j].band);
      EXPECT_EQ(a.spectra[j].components, b.spectra[j].components);
      EXPECT_EQ(a.spectra[j].gain, b.spectra[j].gain);
      EXPECT_EQ(a.spectra[j].flat_by_rms, b.spectra[j].flat_by_rms);
      EXPECT_EQ(a.spectra[j].level, b.spectra[j].level);
      EXPECT_EQ(a.spectra[j].rms, b.spectra[j].rms);
      EXPECT_EQ(a.spectra[j].length, b.spectra[j].length);
      EXPECT_EQ(a.spectra[j].airspeed, b.spectra[j].airspeed);
      EXPECT_EQ(a.spectra[j].points, b.spectra[j].points);
      EXPECT_EQ(a.spectra[j].realisation.phase, b.spectra[j].realisation.phase);
    }
  }
  EXPECT_EQ(s.reference[3].steps.size(), 1u);
  EXPECT_EQ(again.reference[3].steps[0].value, 0.5);
  EXPECT_EQ(again.reference[3].gusts[0].length, 0.5);
  EXPECT_EQ(s.disturbance[5].spectra.size(), 3u);
  EXPECT_EQ(s.disturbance[5].spectra[0].components, 256);  // the default
  EXPECT_EQ(s.disturbance[5].spectra[2].points.size(), 3u);
  // Every key of a term is written, the flat ones with the key they were given by.
  for (std::string_view key :
       {"{shape: flat, band: [1, 30], components: 256, gain: 1, level: 0.01}",
        "{shape: flat, band: [0, 20], components: 64, gain: 1, rms: 0.2}",
        "points: [[0, 1], [5, 0.5], [10, 0]]", "rms: 1, length: 30, airspeed: 5",
        "steps: [{time: 1, value: 0.5}]", "gusts: [{start: 2, length: 0.5, amplitude: 0.1}]"}) {
    EXPECT_NE(resolved.find(key), std::string::npos) << key;
  }
  // A signal without the new terms resolves as before.
  EXPECT_NE(resolved.find("phi: {offset: 0, slope: 0, sines: []}"), std::string::npos);
}

}  // namespace
}  // namespace quadsim
