#include "quadsim/core/signal.hpp"

#include <cmath>

namespace quadsim {

SignalValue Signal::evaluate(double t) const {
  // s = offset + slope t + sum a sin(w t + p); ds = slope + sum a w cos(.);
  // dds = -sum a w^2 sin(.)  (SPEC §4)
  SignalValue out{offset + slope * t, slope, 0.0};
  for (const SineTerm& sine : sines) {
    const double angle = sine.omega * t + sine.phase;
    const double s = std::sin(angle);
    const double c = std::cos(angle);
    out.value += sine.amplitude * s;
    out.rate += sine.amplitude * sine.omega * c;
    out.acceleration -= sine.amplitude * sine.omega * sine.omega * s;
  }
  return out;
}

bool Signal::is_zero() const {
  if (offset != 0.0 || slope != 0.0) return false;
  for (const SineTerm& sine : sines) {
    if (sine.amplitude != 0.0) return false;
  }
  return true;
}

}  // namespace quadsim
