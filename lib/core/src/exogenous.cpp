#include "quadsim/core/exogenous.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "quadsim/core/simd.hpp"
#include "quadsim/core/sincos.hpp"

namespace quadsim {

namespace {

// The spectrum kernels sum into kLanes partial sums reduced in one fixed order.
// They are compiled for AVX2 and for baseline x86-64 (the Debian target), the
// better one chosen at load time. Neither may contract a b + c into an FMA (AVX2
// has none; an AVX-512F clone would, and AVX-512 on this project's machine is no
// faster): so every machine computes the same bits, and the golden table of a
// spectrum scenario holds bit for bit everywhere (measured: an FMA clone moved
// configs/beyond/dryden_helix.yaml's final |e_x| by 1.3e-3 relative).
constexpr std::size_t kLanes = 8;
using Lanes = std::array<double, kLanes>;

double total(const Lanes& l) {
  return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define QUADSIM_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QUADSIM_SIMD_CLONES
#endif

static_assert(ExogenousSource::kSpectrumResyncSteps % ExogenousSource::kBlockSteps == 0);
constexpr std::size_t kTurns = ExogenousSource::kBlockSteps;

// (S, C) = a (sin, cos)(x) turned by h, with (cr, sr) = (cos, sin)(h):
//   S' = S cr + C sr, C' = C cr - S sr (angle addition); n is a multiple of kLanes.

/// Four doubles: one AVX2 register, two SSE2 registers in the baseline clone.
/// Quads never cross a call (load and store are always inlined), so GCC's note
/// that their calling convention differs between the clones does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
using Quad = double __attribute__((vector_size(4 * sizeof(double))));
constexpr std::size_t kQuadsPerGroup = kLanes / 4;

[[gnu::always_inline]] inline Quad load(const double* p) {
  Quad q;
  std::memcpy(&q, p, sizeof q);
  return q;
}
[[gnu::always_inline]] inline void store(double* p, Quad q) { std::memcpy(p, &q, sizeof q); }

/// turn_and_sum on the Groups groups of kLanes phasors from j, turned together:
/// their rotations are independent, so one group's multiplies fill the latency of
/// another's. Each lane still adds the groups in index order, as one group at a
/// time would, so the sums have the same bits.
template <std::size_t Groups>
[[gnu::always_inline]] inline void turn_groups(double* __restrict s, double* __restrict c,
                                               const double* __restrict cr,
                                               const double* __restrict sr,
                                               const double* __restrict weight, std::size_t j,
                                               Lanes* __restrict value,
                                               Lanes* __restrict weighted) {
  constexpr std::size_t kQuads = Groups * kQuadsPerGroup;
  Quad qs[kQuads], qc[kQuads], qcr[kQuads], qsr[kQuads];
  for (std::size_t q = 0; q < kQuads; ++q) {
    qs[q] = load(s + j + 4 * q);
    qc[q] = load(c + j + 4 * q);
    qcr[q] = load(cr + j + 4 * q);
    qsr[q] = load(sr + j + 4 * q);
  }
  for (std::size_t turn = 0; turn < kTurns; ++turn) {
    for (std::size_t q = 0; q < kQuads; ++q) {
      const Quad turned_sin = qs[q] * qcr[q] + qc[q] * qsr[q];
      qc[q] = qc[q] * qcr[q] - qs[q] * qsr[q];
      qs[q] = turned_sin;
    }
    // Quad q holds lanes 4 (q % kQuadsPerGroup) ... of group q / kQuadsPerGroup.
    for (std::size_t half = 0; half < kQuadsPerGroup; ++half) {
      double* const v = value[turn].data() + 4 * half;
      double* const w = weighted[turn].data() + 4 * half;
      Quad sum = load(v), weighted_sum = load(w);
      for (std::size_t q = half; q < kQuads; q += kQuadsPerGroup) {
        sum += qs[q];
        weighted_sum += load(weight + j + 4 * q) * qs[q];
      }
      store(v, sum);
      store(w, weighted_sum);
    }
  }
  for (std::size_t q = 0; q < kQuads; ++q) {
    store(s + j + 4 * q, qs[q]);
    store(c + j + 4 * q, qc[q]);
  }
}

/// Turns each phasor kTurns times; value_total[j] and weighted_total[j] get the sums
/// of S and weight S after turn j. Two groups of kLanes phasors at a time stay in
/// registers; the kLanes partial sums of a turn are reduced by total().
QUADSIM_SIMD_CLONES
void turn_and_sum(double* __restrict s, double* __restrict c, const double* __restrict cr,
                  const double* __restrict sr, const double* __restrict weight, std::size_t n,
                  double* __restrict value_total, double* __restrict weighted_total) {
  std::array<Lanes, kTurns> value{}, weighted{};
  std::size_t j = 0;
  for (; j + 2 * kLanes <= n; j += 2 * kLanes) {
    turn_groups<2>(s, c, cr, sr, weight, j, value.data(), weighted.data());
  }
  if (j < n) turn_groups<1>(s, c, cr, sr, weight, j, value.data(), weighted.data());
  for (std::size_t turn = 0; turn < kTurns; ++turn) {
    value_total[turn] = total(value[turn]);
    weighted_total[turn] = total(weighted[turn]);
  }
}

/// A phasor's share of a reference's sums: S, w C, -w^2 S, each also weighted.
void add_phasor(double s, double c, double omega, double weight, SignalValue& at_step,
                SignalValue& weighted) {
  const SignalValue share{s, omega * c, -omega * omega * s};
  at_step.value += share.value;
  at_step.rate += share.rate;
  at_step.acceleration += share.acceleration;
  weighted.value += weight * share.value;
  weighted.rate += weight * share.rate;
  weighted.acceleration += weight * share.acceleration;
}

}  // namespace

ExogenousSource::ExogenousSource(const Scenario& scenario) : dt_(scenario.simulation.dt) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    add_signal(i, scenario.reference[i], scenario.seed,
               fmt::format("reference.{}", kChannelNames[i]));
    add_signal(kChannels + i, scenario.disturbance[i], scenario.seed,
               fmt::format("disturbance.{}", kChannelNames[i]));
  }
  beyond_sines_ = !spectrum_.segments.empty() || !steps_.empty() || !gusts_.empty();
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
  SpectrumBlock& block = spectrum_;
  const std::size_t begin = block.omega.size();
  const auto add_component = [&](double omega, double amplitude, double phase) {
    const SinCos2 turn = sin_cos(simd::Double2{0.5 * omega * dt_, omega * dt_});
    block.omega.push_back(omega);
    block.amplitude.push_back(amplitude);
    block.phase.push_back(phase);
    block.midpoint_weight.push_back(0.5 / turn.cos[0]);  // cos(half) > 0: w < pi / dt
    block.cos_full.push_back(turn.cos[1]);
    block.sin_full.push_back(turn.sin[1]);
  };
  for (std::size_t j = 0; j < signal.spectra.size(); ++j) {
    const SpectrumTerm& term = signal.spectra[j];
    const std::string key = spectrum_key(path, j);
    if (!is_realised(term, seed, key)) {
      throw std::logic_error(fmt::format(
          "{}: the spectrum term is not realised for seed {} (call realise_spectra)", key, seed));
    }
    const SpectrumRealisation& r = term.realisation;
    for (std::size_t k = 0; k < r.omega.size(); ++k) {
      add_component(r.omega[k], r.amplitude[k], r.phase[k]);
    }
  }
  // Zero components (a = 0 stays 0 under rotation) fill the last lanes.
  while ((block.omega.size() - begin) % kLanes != 0) add_component(0.0, 0.0, 0.0);
  block.segments.push_back({index, begin, block.omega.size()});
  block.sin.resize(block.omega.size());
  block.cos.resize(block.omega.size());
  spectrum_cache_.emplace_back();
}

void ExogenousSource::seek(long long k) {
  step_ = k;
  sines_.resync(time());
  if (!spectrum_.segments.empty()) resync_spectra();
}

void ExogenousSource::resync_spectra() {
  SpectrumBlock& block = spectrum_;
  const double t = time();
  // Two components an evaluation: each segment has a whole number of SIMD lanes.
  static_assert(kLanes % 2 == 0);
  for (std::size_t i = 0; i < block.omega.size(); i += 2) {
    const SinCos2 phasor = sin_cos(simd::Double2{block.omega[i] * t + block.phase[i],
                                                 block.omega[i + 1] * t + block.phase[i + 1]});
    for (std::size_t k = 0; k < 2; ++k) {
      block.sin[i + k] = block.amplitude[i + k] * phasor.sin[k];
      block.cos[i + k] = block.amplitude[i + k] * phasor.cos[k];
    }
  }
  for (std::size_t g = 0; g < block.segments.size(); ++g) {
    const SpectrumSegment& segment = block.segments[g];
    SpectrumSums& first = spectrum_cache_[g][0];
    first = {};
    for (std::size_t i = segment.begin; i < segment.end; ++i) {
      add_phasor(block.sin[i], block.cos[i], block.omega[i], block.midpoint_weight[i],
                 first.at_step, first.weighted);
    }
  }
  cache_first_ = step_;
  spectrum_resync_step_ = step_;
  fill_spectrum_cache();
}

void ExogenousSource::fill_spectrum_cache() {
  SpectrumBlock& block = spectrum_;
  for (std::size_t g = 0; g < block.segments.size(); ++g) {
    const SpectrumSegment& segment = block.segments[g];
    SpectrumCache& cache = spectrum_cache_[g];
    const std::size_t b = segment.begin, n = segment.end - segment.begin;
    if (segment.signal >= kChannels) {
      // A disturbance: the values only, vectorised.
      std::array<double, kTurns> value, weighted;
      turn_and_sum(&block.sin[b], &block.cos[b], &block.cos_full[b], &block.sin_full[b],
                   &block.midpoint_weight[b], n, value.data(), weighted.data());
      for (std::size_t turn = 0; turn < kTurns; ++turn) {
        cache[turn + 1].at_step.value = value[turn];
        cache[turn + 1].weighted.value = weighted[turn];
      }
      continue;
    }
    // A reference: the rate and acceleration too (rare; not vectorised).
    for (std::size_t turn = 1; turn <= kTurns; ++turn) cache[turn] = {};
    for (std::size_t i = b; i < segment.end; ++i) {
      double s = block.sin[i], c = block.cos[i];
      for (std::size_t turn = 1; turn <= kTurns; ++turn) {
        const double turned_sin = s * block.cos_full[i] + c * block.sin_full[i];
        c = c * block.cos_full[i] - s * block.sin_full[i];
        s = turned_sin;
        add_phasor(s, c, block.omega[i], block.midpoint_weight[i], cache[turn].at_step,
                   cache[turn].weighted);
      }
      block.sin[i] = s;
      block.cos[i] = c;
    }
  }
}

void ExogenousSource::advance() {
  ++step_;
  if (step_ % kResyncSteps == 0) {
    sines_.resync(time());
  } else {
    sines_.advance();
  }
  advance_spectra();
}

void ExogenousSource::advance_beyond_sines() {
  ++step_;
  advance_spectra();
}

void ExogenousSource::advance_spectra() {
  if (spectrum_.segments.empty() || step_ - cache_first_ < static_cast<long long>(kTurns)) return;
  // The cache is used up; the phasors are at t_step_.
  if (step_ - spectrum_resync_step_ >= kSpectrumResyncSteps) {
    resync_spectra();
    return;
  }
  for (SpectrumCache& cache : spectrum_cache_) cache[0] = cache[kTurns];
  cache_first_ = step_;
  fill_spectrum_cache();
}

void ExogenousSource::at_step(Exogenous& out) const {
  sines_.at(false, time(), out);
  if (beyond_sines_) {
    add_terms_beyond_sines(false, time(), out);
  }
}

void ExogenousSource::at_midpoint(Exogenous& out) const {
  const double t = time() + 0.5 * dt_;
  sines_.at(true, t, out);
  if (beyond_sines_) {
    add_terms_beyond_sines(true, t, out);
  }
}

void ExogenousSource::add_terms_beyond_sines(bool midpoint, double t, Exogenous& out) const {
  // The terms of SPEC §12.2, after the sines, in the order Signal::evaluate adds them.
  const auto add = [&out](std::size_t signal, const SignalValue& value) {
    if (signal < kChannels) {
      out.reference[signal] += value.value;
      out.reference_rate[signal] += value.rate;
      out.reference_acceleration[signal] += value.acceleration;
    } else {
      out.disturbance[signal - kChannels] += value.value;
    }
  };
  const auto j = static_cast<std::size_t>(step_ - cache_first_);
  for (std::size_t g = 0; g < spectrum_.segments.size(); ++g) {
    const SpectrumCache& cache = spectrum_cache_[g];
    const std::size_t signal = spectrum_.segments[g].signal;
    if (!midpoint) {
      add(signal, cache[j].at_step);
    } else if (signal >= kChannels) {
      out.disturbance[signal - kChannels] += cache[j].weighted.value + cache[j + 1].weighted.value;
    } else {
      // sin(x + h/2) = (sin x + sin(x + h)) / (2 cos(h/2)), and alike for cos.
      const SignalValue &now = cache[j].weighted, &next = cache[j + 1].weighted;
      add(signal, {now.value + next.value, now.rate + next.rate,
                   now.acceleration + next.acceleration});
    }
  }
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
