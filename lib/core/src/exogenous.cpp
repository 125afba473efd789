#include "quadsim/core/exogenous.hpp"

#include <cmath>

namespace quadsim {

ExogenousSource::ExogenousSource(const std::array<Signal, kChannels>& references,
                                 const std::array<Signal, kChannels>& disturbances, double dt)
    : dt_(dt) {
  const auto add_signal = [&](std::size_t index, const Signal& signal) {
    offset_[index] = signal.offset;
    slope_[index] = signal.slope;
    for (const SineTerm& sine : signal.sines) {
      if (sine.amplitude == 0.0) continue;
      const double half = 0.5 * sine.omega * dt, full = sine.omega * dt;
      terms_.push_back({index, sine.amplitude, sine.amplitude * sine.omega,
                        sine.amplitude * sine.omega * sine.omega, sine.omega, sine.phase,
                        std::cos(half), std::sin(half), std::cos(full), std::sin(full)});
    }
  };
  for (std::size_t i = 0; i < kChannels; ++i) {
    add_signal(i, references[i]);
    add_signal(kChannels + i, disturbances[i]);
  }
  phasors_.resize(terms_.size());
  midpoint_phasors_.resize(terms_.size());
  seek(0);
}

void ExogenousSource::seek(long long k) {
  step_ = k;
  resync();
}

void ExogenousSource::resync() {
  const double t = time();
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const double angle = terms_[j].omega * t + terms_[j].phase;
    phasors_[j] = {std::sin(angle), std::cos(angle)};
  }
}

void ExogenousSource::advance() {
  ++step_;
  if (step_ % kResyncSteps == 0) {
    resync();
    return;
  }
  // sin(a + h) = sin a cos h + cos a sin h; cos(a + h) = cos a cos h - sin a sin h.
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& term = terms_[j];
    const Phasor p = phasors_[j];
    phasors_[j] = {p.sin * term.cos_full + p.cos * term.sin_full,
                   p.cos * term.cos_full - p.sin * term.sin_full};
  }
}

void ExogenousSource::at_midpoint(Exogenous& out) const {
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& term = terms_[j];
    const Phasor p = phasors_[j];
    midpoint_phasors_[j] = {p.sin * term.cos_half + p.cos * term.sin_half,
                            p.cos * term.cos_half - p.sin * term.sin_half};
  }
  evaluate(midpoint_phasors_, time() + 0.5 * dt_, out);
}

void ExogenousSource::evaluate(const std::vector<Phasor>& phasors, double t,
                               Exogenous& out) const {
  // s = offset + slope t + sum a sin; ds = slope + sum a w cos; dds = -sum a w^2 sin
  for (std::size_t i = 0; i < kChannels; ++i) {
    out.reference[i] = offset_[i] + slope_[i] * t;
    out.reference_rate[i] = slope_[i];
    out.reference_acceleration[i] = 0.0;
    out.disturbance[i] = offset_[kChannels + i] + slope_[kChannels + i] * t;
  }
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& term = terms_[j];
    const Phasor& p = phasors[j];
    if (term.signal < kChannels) {
      out.reference[term.signal] += term.amplitude * p.sin;
      out.reference_rate[term.signal] += term.amplitude_omega * p.cos;
      out.reference_acceleration[term.signal] -= term.amplitude_omega_sq * p.sin;
    } else {
      out.disturbance[term.signal - kChannels] += term.amplitude * p.sin;
    }
  }
}

}  // namespace quadsim
