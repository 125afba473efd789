#include "quadsim/core/signal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadsim/core/sincos.hpp"

namespace quadsim {

namespace {

// s += a sin(w t + p); ds += a w cos(.); dds -= a w^2 sin(.)  (SPEC §4)
void add_sine(double amplitude, double omega, double phase, double t, SignalValue& out) {
  const double angle = omega * t + phase;
  const auto [s, c] = sin_cos(angle);
  out.value += amplitude * s;
  out.rate += amplitude * omega * c;
  out.acceleration -= amplitude * omega * omega * s;
}

bool all_zero(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return v == 0.0; });
}

}  // namespace

void GustTerm::add_to(double t, SignalValue& out) const {
  if (t < start || t > start + length) return;
  const double angle = 2.0 * std::numbers::pi * (t - start) / length;
  const auto [s, c] = sin_cos(angle);
  out.value += 0.5 * amplitude * (1.0 - c);
  out.rate += amplitude * std::numbers::pi / length * s;
  out.acceleration += 2.0 * amplitude * std::numbers::pi * std::numbers::pi / (length * length) * c;
}

SignalValue Signal::evaluate(double t) const {
  SignalValue out{offset + slope * t, slope, 0.0};
  for (const SineTerm& sine : sines) add_sine(sine.amplitude, sine.omega, sine.phase, t, out);
  for (const SpectrumTerm& term : spectra) {
    const SpectrumRealisation& r = term.realisation;
    for (std::size_t k = 0; k < r.omega.size(); ++k) {
      add_sine(r.amplitude[k], r.omega[k], r.phase[k], t, out);
    }
  }
  for (const StepTerm& step : steps) step.add_to(t, out);
  for (const GustTerm& gust : gusts) gust.add_to(t, out);
  return out;
}

bool Signal::is_zero() const {
  if (offset != 0.0 || slope != 0.0) return false;
  const auto zero_sine = [](const SineTerm& sine) { return sine.amplitude == 0.0; };
  const auto zero_step = [](const StepTerm& step) { return step.value == 0.0; };
  const auto zero_gust = [](const GustTerm& gust) { return gust.amplitude == 0.0; };
  const auto zero_spectrum = [](const SpectrumTerm& term) {
    return all_zero(spectrum_amplitudes(term));
  };
  return std::all_of(sines.begin(), sines.end(), zero_sine) &&
         std::all_of(steps.begin(), steps.end(), zero_step) &&
         std::all_of(gusts.begin(), gusts.end(), zero_gust) &&
         std::all_of(spectra.begin(), spectra.end(), zero_spectrum);
}

}  // namespace quadsim
