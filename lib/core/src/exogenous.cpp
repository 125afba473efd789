#include "quadsim/core/exogenous.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace quadsim {

// A single run's convolutions (spectrum_terms.hpp) are compiled for AVX2 and
// for baseline x86-64 (the Debian target), the better one chosen at load time.
// Neither may contract a b + c into an FMA (AVX2 has none; an AVX-512F clone
// would): so every machine computes the same bits, and the golden table of a
// spectrum scenario holds bit for bit everywhere.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define QUADSIM_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QUADSIM_SIMD_CLONES
#endif

namespace spectrum_kernel {

// Four pairs of a stage to a vector (one AVX2 register, two SSE2 ones).
QUADSIM_SIMD_CLONES
void convolve_one(double* re, double* im, std::size_t length, const double* kernel_re,
                  const double* kernel_im, const double* twiddle_re, const double* twiddle_im) {
  convolve<4>(re, im, length, kernel_re, kernel_im, twiddle_re, twiddle_im);
}

}  // namespace spectrum_kernel

ExogenousSource::ExogenousSource(const Scenario& scenario)
    : dt_(scenario.simulation.dt), spectra_(scenario.simulation.dt) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    add_signal(i, scenario.reference[i], scenario.seed,
               fmt::format("reference.{}", kChannelNames[i]));
    add_signal(kChannels + i, scenario.disturbance[i], scenario.seed,
               fmt::format("disturbance.{}", kChannelNames[i]));
  }
  beyond_sines_ = !spectra_.empty() || steps_or_gusts();
  seek(0);
}

void ExogenousSource::add_signal(std::size_t index, const Signal& signal, std::uint64_t seed,
                                 std::string_view path) {
  sines_.set_line(index, signal.offset, signal.slope);
  for (const SineTerm& sine : signal.sines) {
    if (sine.amplitude != 0.0) sines_.add(index, sine.amplitude, sine.omega, sine.phase, dt_);
  }
  for (const StepTerm& step : signal.steps) steps_.push_back({index, step});
  for (const GustTerm& gust : signal.gusts) gusts_.push_back({index, gust});

  if (signal.spectra.empty()) return;
  for (std::size_t j = 0; j < signal.spectra.size(); ++j) {
    const SpectrumTerm& term = signal.spectra[j];
    const std::string key = spectrum_key(path, j);
    if (!is_realised(term, seed, key)) {
      throw std::logic_error(fmt::format(
          "{}: the spectrum term is not realised for seed {} (call realise_spectra)", key, seed));
    }
    const SpectrumRealisation& r = term.realisation;
    spectra_.add_term(index, term.band[0], term.step(), r.omega, r.amplitude, r.phase);
  }
}

void ExogenousSource::seek(long long k) {
  step_ = k;
  sines_.resync(time());
  spectra_.seek(k);
}

void ExogenousSource::advance() {
  advance_sines();
  spectra_.advance();
}

void ExogenousSource::advance_sines() {
  ++step_;
  if (step_ % kResyncSteps == 0) {
    sines_.resync(time());
  } else {
    sines_.advance();
  }
}

void ExogenousSource::step(Exogenous& midpoint, Exogenous& next) {
  if ((step_ + 1) % kResyncSteps == 0) {
    at_midpoint(midpoint);
    advance();
    at_step(next);
    return;
  }
  const double t_mid = time() + 0.5 * dt_;  // at_midpoint's
  ++step_;
  sines_.step(t_mid, time(), midpoint, next);
  if (beyond_sines_) {  // each signal's terms in at_midpoint's and at_step's order
    add_beyond_sines(true, t_mid, midpoint);
    spectra_.advance();
    add_beyond_sines(false, time(), next);
  }
}

void ExogenousSource::at_step(Exogenous& out) const {
  sines_.at(false, time(), out);
  if (beyond_sines_) add_beyond_sines(false, time(), out);
}

void ExogenousSource::at_midpoint(Exogenous& out) const {
  const double t = time() + 0.5 * dt_;
  sines_.at(true, t, out);
  if (beyond_sines_) add_beyond_sines(true, t, out);
}

void ExogenousSource::add_beyond_sines(bool midpoint, double t, Exogenous& out) const {
  spectra_.add_to(midpoint, out);
  add_steps_and_gusts(t, out);
}

void ExogenousSource::add_steps_and_gusts(double t, Exogenous& out) const {
  // The terms of SPEC §12.2 after the sines and spectra, in the order
  // Signal::evaluate adds them.
  const auto add = [&out](std::size_t signal, const SignalValue& term) {
    add_to_signal(signal, term.value, term.rate, term.acceleration, out);
  };
  for (const auto& [signal, step] : steps_) {
    SignalValue value;
    step.add_to(t, value);
    add(signal, value);
  }
  for (const auto& [signal, gust] : gusts_) {
    SignalValue value;
    gust.add_to(t, value);
    add(signal, value);
  }
}

}  // namespace quadsim
