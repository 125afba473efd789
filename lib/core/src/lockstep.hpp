// The loop of SPEC §6 and §13.3 over lanes (docs/design.md, "Batches"): measure
// -> observe and control (at every step, or at the samples of a sampled
// controller) -> integrate -> record, for 1 to 8 scenarios of one batch_key at
// once, lane k scenario k's. T = double is the single run. What depends on the
// closed-loop state (the law, the observer, the plant, the integrator, the
// metrics) is computed on all lanes at once with the same operations as a single
// run, and so are the signals' sines and spectra, gathered from each lane's own
// single-run source; the sensor's draws and the signals' steps and gusts come
// from each lane's own single-run objects. A lane that diverges is finished there, as its single run
// would be; its lanes compute on, unused, until the batch ends.
#pragma once

#include <array>
#include <optional>
#include <type_traits>

#include "closed_loop_impl.hpp"
#include "quadsim/core/exogenous.hpp"
#include "quadsim/core/integrator.hpp"
#include "quadsim/core/metrics.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/core/sine_terms.hpp"
#include "quadsim/core/spectrum_terms.hpp"
#include "run_support.hpp"

namespace quadsim::lockstep {

// SPEC §5.3: a state component beyond this ends the run as diverged.
inline constexpr double kDivergenceBound = 1e6;
// How often (in steps) the loop asks RunOptions::should_stop.
inline constexpr long long kStopPollSteps = 4096;

/// Lane k of the values of a batch.
template <class T>
Exogenous lane_of(const ExogenousOf<T>& exo, std::size_t k) {
  Exogenous one;
  for (std::size_t i = 0; i < kChannels; ++i) {
    one.reference[i] = simd::lane(exo.reference[i], k);
    one.reference_rate[i] = simd::lane(exo.reference_rate[i], k);
    one.reference_acceleration[i] = simd::lane(exo.reference_acceleration[i], k);
    one.disturbance[i] = simd::lane(exo.disturbance[i], k);
  }
  return one;
}

/// What the records and messages read of the law, lane k's.
template <class T>
LoopOutputs lane_of(const LoopOutputsOf<T>& law, std::size_t k) {
  LoopOutputs one;
  for (std::size_t i = 0; i < kInputs; ++i) one.control[i] = simd::lane(law.control[i], k);
  for (std::size_t i = 0; i < kChannels; ++i) {
    one.sliding_surface[i] = simd::lane(law.sliding_surface[i], k);
    one.measurement[i] = simd::lane(law.measurement[i], k);
  }
  one.attitude.cos_phi_cos_theta = simd::lane(law.attitude.cos_phi_cos_theta, k);
  // Attitude mode: the filter's references, which the records report.
  const auto reference = [k](const ChannelReferenceOf<T>& of) {
    return ChannelReference{simd::lane(of.value, k), simd::lane(of.rate, k),
                            simd::lane(of.acceleration, k)};
  };
  one.tilt = {reference(law.tilt.phi), reference(law.tilt.theta)};
  one.tilt_command = {simd::lane(law.tilt_command.phi, k), simd::lane(law.tilt_command.theta, k)};
  // Rotors: a held law's omega_c, which the plant view of a replayed sample reads.
  for (std::size_t i = 0; i < kRotors; ++i) {
    one.rotor_command.speed[i] = simd::lane(law.rotor_command.speed[i], k);
  }
  return one;
}

template <class T>
ObserverEstimates lane_of(const ObserverEstimatesOf<T>& estimates, std::size_t k) {
  ObserverEstimates one;
  for (std::size_t i = 0; i < kChannels; ++i) {
    one.position[i] = simd::lane(estimates.position[i], k);
    one.velocity[i] = simd::lane(estimates.velocity[i], k);
    one.disturbance[i] = simd::lane(estimates.disturbance[i], k);
  }
  return one;
}

template <class T>
HeldSample lane_of(const HeldSampleOf<T>& held, std::size_t k) {
  return {lane_of(held.outputs, k), lane_of(held.estimates, k)};
}

template <class T>
PlantView lane_of(const PlantViewOf<T>& view, std::size_t k) {
  PlantView one;
  for (std::size_t i = 0; i < kRotors; ++i) {
    one.applied[i] = simd::lane(view.applied[i], k);
    one.rotor_speed[i] = simd::lane(view.rotor_speed[i], k);
  }
  for (std::size_t i = 0; i < kChannels; ++i) {
    one.lumped_disturbance[i] = simd::lane(view.lumped_disturbance[i], k);
  }
  return one;
}

template <class Layout, class T>
std::array<double, Layout::size> lane_of(const StateOf<Layout, T>& x, std::size_t k) {
  std::array<double, Layout::size> one;
  for (std::size_t i = 0; i < Layout::size; ++i) one[i] = simd::lane(x[i], k);
  return one;
}

/// Runs scenarios[0..count) (count <= lanes of T, one batch_key) into
/// results[0..count), with recorders[k] (or none).
template <class Layout, class T>
void run_lanes(const Scenario* scenarios, std::size_t count, const RunOptions& options,
               Recorder* const* recorders, RunResult* results) {
  constexpr std::size_t kLanes = simd::kLaneCount<T>;
  using State = StateOf<Layout, T>;
  using Exo = ExogenousOf<T>;

  // Each lane's single-run pieces, made and destroyed by run_support; the lanes
  // beyond `count` repeat the last one.
  struct Pieces {
    std::array<run_support::LanePieces*, kLanes> lane{};
    ~Pieces() {
      for (run_support::LanePieces* pieces : lane) run_support::destroy(pieces);
    }
  } pieces;
  std::array<const ClosedLoop*, kLanes> loops{};
  std::array<ExogenousSource*, kLanes> signals{};
  std::array<SensorModel*, kLanes> sensors{};
  for (std::size_t k = 0; k < kLanes; ++k) {
    if (k < count) pieces.lane[k] = run_support::make_lane_pieces(scenarios[k]);
    run_support::LanePieces& lane = *pieces.lane[k < count ? k : count - 1];
    loops[k] = &run_support::loop_of(lane);
    signals[k] = &run_support::signals_of(lane);
    sensors[k] = &run_support::sensor_of(lane);
  }

  const Scenario& first = scenarios[0];
  const double dt = first.simulation.dt;
  const long long n_steps = first.steps();
  const bool rk4 = first.simulation.integrator == IntegratorKind::rk4;
  const long long every = options.every < 1 ? 1 : options.every;
  const bool record = options.record && recorders != nullptr;
  // A sampled controller (SPEC §13.3) computes the law and steps the observer at
  // every sample_steps-th step and holds them in between; never the paper's pieces.
  const long long sample_steps = Layout::paper_pieces ? 0 : first.sample_steps();
  const bool sampled = sample_steps > 0;

  // The batch's loop and sensor: lane 0's own for a single run.
  std::optional<ClosedLoopOf<T>> batch_loop;
  std::optional<SensorLanes<T>> batch_sensor;
  std::array<const SensorModel*, kLanes> lane_sensors{};
  if constexpr (!simd::kScalar<T>) {
    batch_loop.emplace(
        ClosedLoopOf<T>::gather([&](std::size_t k) -> const ClosedLoop& { return *loops[k]; }));
    for (std::size_t k = 0; k < kLanes; ++k) lane_sensors[k] = sensors[k];
    batch_sensor.emplace(lane_sensors.data(), kLanes);
  }
  const auto& loop = [&]() -> const ClosedLoopOf<T>& {
    if constexpr (simd::kScalar<T>) {
      return *loops[0];
    } else {
      return *batch_loop;
    }
  }();
  const auto& sensor = [&]() -> const SensorOf<T>& {
    if constexpr (simd::kScalar<T>) {
      return *sensors[0];
    } else {
      return *batch_sensor;
    }
  }();
  // Without a sensor (batch_key: all lanes alike) a draw holds nothing new.
  const bool sensor_active = sensors[0]->active();
  const auto draw = [&] {
    if (!sensor_active) return;
    for (std::size_t k = 0; k < count; ++k) sensors[k]->draw();
    if constexpr (!simd::kScalar<T>) batch_sensor->held();
  };
  // The signals: a single run's source. A batch turns its lanes' spectra at once
  // (batch_key: the same components), and their sines when they are the same
  // terms (each lane its own values; otherwise each lane's source turns its
  // own); each lane's source adds its steps and gusts.
  std::optional<SineTermsOf<T>> batch_sines;
  std::optional<PackedSinesOf<T>> packed_sines;  // when the lanes' are alike, values and all
  typename PackedSinesOf<T>::Signals one_mid, one_next;  // their signals, every lane's
  std::optional<SpectrumTermsOf<T>> batch_spectra;
  bool steps_or_gusts = false;
  if constexpr (!simd::kScalar<T>) {
    bool same_terms = true;
    const SineTermsOf<double>& first_sines = signals[0]->sines();
    for (std::size_t k = 1; k < count; ++k) {
      const SineTermsOf<double>& sines = signals[k]->sines();
      same_terms = same_terms && sines.size() == first_sines.size();
      for (std::size_t j = 0; same_terms && j < sines.size(); ++j) {
        same_terms = sines.signal_of(j) == first_sines.signal_of(j);
      }
    }
    bool same_values = same_terms;
    for (std::size_t k = 1; same_values && k < count; ++k) {
      same_values = signals[k]->sines().same_values(first_sines);
    }
    if (same_values) {
      packed_sines.emplace(first_sines);
    } else if (same_terms) {
      batch_sines.emplace(SineTermsOf<T>::gather(
          [&](std::size_t k) -> const SineTermsOf<double>& { return signals[k]->sines(); }));
    }
    batch_spectra.emplace(SpectrumTermsOf<T>::gather(
        [&](std::size_t k) -> const SpectrumTermsOf<double>& { return signals[k]->spectra(); }));
    for (std::size_t k = 0; k < count; ++k) {
      steps_or_gusts = steps_or_gusts || signals[k]->steps_or_gusts();
    }
  }
  // RK4's stages take the packed signals themselves when nothing else adds to
  // them and a stage's law is not held (sampled): no lane's copy to store.
  const bool stages_take_packed =
      packed_sines && batch_spectra->empty() && !steps_or_gusts && !sampled && rk4;
  // Lane k of `out` from `one`, lane k's signals.
  const auto set_lane = [](Exo& out, std::size_t k, const Exogenous& one) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      simd::set_lane(out.reference[i], k, one.reference[i]);
      simd::set_lane(out.reference_rate[i], k, one.reference_rate[i]);
      simd::set_lane(out.reference_acceleration[i], k, one.reference_acceleration[i]);
      simd::set_lane(out.disturbance[i], k, one.disturbance[i]);
    }
  };
  // Every lane of `out` from `one`.
  const auto broadcast = [](const typename PackedSinesOf<T>::Signals& one, Exo& out) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      out.reference[i] = simd::broadcast<T>(one.reference[i]);
      out.reference_rate[i] = simd::broadcast<T>(one.reference_rate[i]);
      out.reference_acceleration[i] = simd::broadcast<T>(one.reference_acceleration[i]);
      out.disturbance[i] = simd::broadcast<T>(one.disturbance[i]);
    }
  };
  // A batch's spectra, steps and gusts at t_k, or at its midpoint t, after its sines.
  const auto add_beyond_sines = [&](bool midpoint, double t, Exo& out) {
    batch_spectra->add_to(midpoint, out);
    if (!steps_or_gusts) return;
    for (std::size_t k = 0; k < kLanes; ++k) {
      Exogenous one = lane_of(out, k < count ? k : count - 1);
      if (k < count) signals[k]->add_steps_and_gusts(t, one);
      set_lane(out, k, one);
    }
  };
  // The signals at t_k, or at its midpoint t: sines, spectra, steps and gusts,
  // in the order Signal::evaluate adds them.
  const auto signals_at = [&](bool midpoint, double t, Exo& out) {
    if constexpr (simd::kScalar<T>) {
      midpoint ? signals[0]->at_midpoint(out) : signals[0]->at_step(out);
    } else {
      if (packed_sines) {
        auto& one = midpoint ? one_mid : one_next;
        packed_sines->at(midpoint, t, one);
        broadcast(one, out);
      } else if (batch_sines) {
        batch_sines->at(midpoint, t, out);
      } else {
        Exogenous one;
        for (std::size_t k = 0; k < kLanes; ++k) {
          if (k < count) signals[k]->sines().at(midpoint, t, one);
          set_lane(out, k, one);
        }
      }
      add_beyond_sines(midpoint, t, out);
    }
  };
  // The signals from t_k to t_{k+1} (k + 1 = next), as ExogenousSource::advance.
  const auto advance_signals = [&](long long next) {
    if constexpr (simd::kScalar<T>) {
      signals[0]->advance();
    } else {
      // Either kind of the batch's sines: at t_{k+1} directly every kResyncSteps.
      const auto turn = [&](auto& sines) {
        if (next % ExogenousSource::kResyncSteps == 0) {
          sines.resync(static_cast<double>(next) * dt);
        } else {
          sines.advance();
        }
      };
      if (packed_sines) {
        turn(*packed_sines);
      } else if (batch_sines) {
        turn(*batch_sines);
      } else {
        for (std::size_t k = 0; k < count; ++k) signals[k]->advance_sines();
      }
      batch_spectra->advance();
    }
  };
  // RK4's signals from t_k to t_{k+1} (k + 1 = next): at the midpoint into `mid`,
  // advance_signals, at t_{k+1} into `end`, with one pass over the sines (the
  // same values) where no resync falls.
  const auto step_signals = [&](long long next, double t_mid, double t_next, Exo& mid,
                                Exo& end) {
    if constexpr (simd::kScalar<T>) {
      signals[0]->step(mid, end);
    } else {
      if (!(batch_sines || packed_sines) || next % ExogenousSource::kResyncSteps == 0) {
        signals_at(true, t_mid, mid);
        advance_signals(next);
        signals_at(false, t_next, end);
        return;
      }
      if (packed_sines) {
        packed_sines->step(t_mid, t_next, one_mid, one_next);
        if (!stages_take_packed) broadcast(one_mid, mid);
        broadcast(one_next, end);
      } else {
        batch_sines->step(t_mid, t_next, mid, end);
      }
      add_beyond_sines(true, t_mid, mid);
      batch_spectra->advance();
      add_beyond_sines(false, t_next, end);
    }
  };

  // Without mismatch or rotors (the batch_key's) f - f_hat is exactly 0 and
  // delta = d (SPEC §13.7): the paper's pieces have neither.
  const bool rotors = !Layout::paper_pieces && first.rotors();
  const bool lumped_is_disturbance =
      Layout::paper_pieces || (first.controller.model.empty() && !rotors);
  MetricsAccumulatorOf<T> metrics(dt, lumped_is_disturbance);
  ActuatorMetricsAccumulatorOf<T> actuator_metrics(dt);
  Rk4Workspace<State> workspace;
  State k1;
  // The law's outputs at t_k; a sampled controller's since its last sample, with
  // the observer values that computed them, and the sample's before.
  HeldSampleOf<T> held, previous_held;
  LoopOutputsOf<T>& outputs = held.outputs;
  // What held at last_good: `held`, or the sample's before when a sample since
  // (whose law failed in some lane) replaced it.
  const HeldSampleOf<T>* held_at_last_good = &held;
  long long steps_to_sample = 0;  // counts down to the next sample
  LoopOutputsOf<T> stage_outputs;
  Exo exo_a, exo_b, exo_mid;
  Exo* exo_start = &exo_a;  // signals at t_k
  Exo* exo_end = &exo_b;    // signals at t_{k+1}
  // Attitude mode: psi_d's rotation at each stage time, taken once (the law took
  // it in each evaluation): RK4's stages 2 and 3 share t + h/2, and step k's
  // t + h is step k+1's t. Elsewhere the calls are the ones they were: passed in
  // every layout, the argument made the 8-lane case-3 stage compile otherwise,
  // 3 to 4 % slower (docs/performance.md).
  constexpr bool kYaw = Layout::has_command_filter && !simd::kScalar<T>;
  YawRotationOf<T> yaw_a, yaw_b, yaw_mid;
  YawRotationOf<T>* yaw_start = &yaw_a;
  YawRotationOf<T>* yaw_end = &yaw_b;
  const auto take_yaw = [](T psi_d, YawRotationOf<T>* yaw) {
    if constexpr (kYaw) *yaw = yaw_rotation(psi_d);
  };
  PlantViewOf<T> view{};  // applied inputs, rotor speeds and delta at t_k, with mismatch or rotors
  long long last_recorded = -1;
  long long steps_to_record = 0;  // counts down to the next k that is a multiple of every
  long long last_good = -1;       // last sample whose inputs were computed
  double last_good_time = 0.0;
  std::array<bool, kLanes> running{};
  std::size_t lanes_running = count;
  for (std::size_t k = 0; k < count; ++k) running[k] = true;

  signals_at(false, 0.0, *exo_start);
  if (!sampled) take_yaw(exo_start->reference[2], yaw_start);
  draw();  // n_0, which y_0 and q_hat(0) use (SPEC §12.3)
  // x_k and x_{k-1} (the last good sample's state when the law fails at t_k); the
  // step writes x_{k+1} over x_{k-1}, and the two swap: no state is copied.
  std::array<State, 2> states;
  State* x_now = &states[0];
  State* x_before = &states[1];
  for (std::size_t k = 0; k < kLanes; ++k) {
    std::array<double, Layout::size> x0;
    run_support::initial_state<Layout>(*loops[k], lane_of(*exo_start, k), *sensors[k],
                                       x0.data());
    for (std::size_t i = 0; i < Layout::size; ++i) simd::set_lane(states[0][i], k, x0[i]);
  }
  states[1] = states[0];

  /// Ends lane k's run: its status, and the metrics of the samples so far.
  const auto finish = [&](std::size_t k, RunStatus status, std::string detail) {
    RunResult& result = results[k];
    result.status = status;
    result.status_detail = std::move(detail);
    result.steps_completed = last_good < 0 ? 0 : last_good;
    result.end_time = last_good_time;
    result.metrics = metrics.lane(k).finish();
    if (rotors) {
      result.metrics.has_actuators = true;
      result.metrics.actuators = actuator_metrics.lane(k).finish();
    }
    running[k] = false;
    --lanes_running;
  };
  /// A lane diverges: records its last good sample (if decimation skipped it),
  /// so that its stored trajectory reaches the failure, and ends it.
  const auto diverge = [&](std::size_t k, const State& state_at_last_good, std::string detail) {
    if (record && recorders[k] != nullptr && last_good >= 0 && last_recorded != last_good) {
      const auto state = lane_of<Layout, T>(state_at_last_good, k);
      if (sampled) {
        run_support::record_held<Layout>(*recorders[k], scenarios[k], *loops[k], state.data(),
                                         last_good, last_good_time,
                                         lane_of(*held_at_last_good, k));
      } else {
        run_support::record_replayed<Layout>(*recorders[k], scenarios[k], *loops[k], *sensors[k],
                                             state.data(), last_good, last_good_time);
      }
    }
    finish(k, RunStatus::diverged, std::move(detail));
  };

  // The state check's sum |x_i| of a batch's new state (SPEC §5.3) as two
  // partial sums, of the even and the odd i: half the chain of dependent
  // additions.
  std::array<T, 2> abs_sum{};
  bool summed = false;  // abs_sum is the new state's
  const auto add_to_abs_sum = [](std::array<T, 2>& sum, std::size_t i, T component)
                                  __attribute__((always_inline)) {
    sum[i % 2] = i < 2 ? simd::abs_of(component) : sum[i % 2] + simd::abs_of(component);
  };
  // A batch's RK4 combination, LaneState's operations, summing each new
  // component while it is in registers rather than loading x_{k+1} back: case
  // 3's 4-lane step 30 instructions fewer (callgrind).
  const auto rk4_increment_summed = [&](State& out, const State& from, double h6,
                                        const State& d1, const State& d2, const State& d3,
                                        const State& d4) __attribute__((always_inline)) {
    std::array<T, 2> sum;  // in registers: out's stores could alias abs_sum
#pragma GCC unroll 64
    for (std::size_t i = 0; i < Layout::size; ++i) {
      const T component = rk4_component(from, h6, d1, d2, d3, d4, i);
      out[i] = component;
      add_to_abs_sum(sum, i, component);
    }
    abs_sum = sum;
    summed = true;
  };

  // The first failure of each lane within an RK4 step, and what its stage computed.
  bool stage_failed = false;
  std::array<ControlFailure, kLanes> stage_failure{};
  std::array<LoopOutputs, kLanes> stage_law{};

  for (long long k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;  // t_k = k dt, never accumulated
    State& x = *x_now;  // a sample steps the observer and the filter in place (SPEC §13.3)

    if (options.should_stop != nullptr && k % kStopPollSteps == 0 && options.should_stop()) {
      const std::string detail = run_support::interrupted(t, k);
      for (std::size_t j = 0; j < count; ++j) {
        if (running[j]) finish(j, RunStatus::interrupted, detail);
      }
      break;
    }

    // Measure, observe, control at t_k: this is also RK4's first stage.
    FailureOf<T> failure{};
    if (!sampled) {
      if (k > 0) draw();  // one draw per step, held over its stages
      if constexpr (kYaw) {
        failure = loop.template derivative<Layout>(*exo_start, sensor, x, k1, outputs, yaw_start);
      } else {
        failure = loop.template derivative<Layout>(*exo_start, sensor, x, k1, outputs);
      }
    } else if constexpr (!Layout::paper_pieces) {
      if (steps_to_sample == 0) {  // a sample: the law, and the observer's step over Ts
        if (k > 0) draw();  // one draw per sample
        previous_held = held;
        held_at_last_good = &previous_held;
        take_yaw(exo_start->reference[2], yaw_start);
        if constexpr (kYaw) {
          failure = loop.template sample<Layout>(*exo_start, sensor, x, held, yaw_start);
        } else {
          failure = loop.template sample<Layout>(*exo_start, sensor, x, held);
        }
        steps_to_sample = sample_steps;
      }
      --steps_to_sample;
      loop.template held_derivative<Layout>(*exo_start, outputs, x, k1);
    }
    if constexpr (simd::kScalar<T>) {
      if (failure != ControlFailure::none) {
        diverge(0, *x_before, run_support::diverged_in_law(t, k, failure, outputs));
        break;
      }
    } else if (failure.any()) {
      for (std::size_t j = 0; j < count; ++j) {
        if (running[j] && failure.at(j) != ControlFailure::none) {
          diverge(j, *x_before,
                  run_support::diverged_in_law(t, k, failure.at(j), lane_of(outputs, j)));
        }
      }
      if (lanes_running == 0) break;
    }
    last_good = k;
    last_good_time = t;
    if constexpr (!Layout::paper_pieces) held_at_last_good = &held;

    // Record: metrics at full rate, trajectory every Nth sample and the last.
    PerChannelOf<T> tracking_error, d_hat;  // this step's, in registers
    for (std::size_t i = 0; i < kChannels; ++i) {
      tracking_error[i] = exo_start->reference[i] - x[Layout::plant + position_index(i)];
      d_hat[i] = sampled ? held.estimates.disturbance[i] : x[Layout::disturbance_estimate + i];
    }
    if constexpr (Layout::has_command_filter) {  // the filter's phi, theta (SPEC §13.1)
      tracking_error[0] = outputs.tilt.phi.value - x[Layout::plant + position_index(0)];
      tracking_error[1] = outputs.tilt.theta.value - x[Layout::plant + position_index(1)];
    }
    if (lumped_is_disturbance) {
      metrics.add(t, tracking_error, exo_start->disturbance, d_hat, outputs.control);
    } else {
      // A continuous law was evaluated at x itself; a sampled one is held.
      view = loop.template plant_view<Layout>(*exo_start, x, outputs, !sampled);
      metrics.add(t, tracking_error, exo_start->disturbance, d_hat, outputs.control,
                  view.lumped_disturbance);
    }
    if (rotors) actuator_metrics.add(loop.rotors().clamped(outputs.rotor_command), view.rotor_speed);
    // A countdown rather than k % every: a division a step costs more than the
    // recording it decides.
    const bool on_stride = steps_to_record == 0;
    steps_to_record = on_stride ? every - 1 : steps_to_record - 1;
    if (record && (on_stride || k == n_steps)) {
      for (std::size_t j = 0; j < count; ++j) {
        if (!running[j] || recorders[j] == nullptr) continue;
        const auto state = lane_of<Layout, T>(x, j);
        const Exogenous exo = lane_of(*exo_start, j);
        const LoopOutputs law = lane_of(outputs, j);
        PlantView lane_view;
        if (lumped_is_disturbance) {  // U1..U4 as commanded, delta = d
          for (std::size_t i = 0; i < kRotors; ++i) lane_view.applied[i] = law.control[i];
          lane_view.lumped_disturbance = exo.disturbance;
        } else {
          lane_view = lane_of(view, j);
        }
        ObserverEstimates estimates;  // a sampled controller's held ones
        if (sampled) estimates = lane_of(held.estimates, j);
        run_support::record<Layout>(*recorders[j], k, t, state.data(), exo, law, lane_view,
                                    sampled ? &estimates : nullptr);
      }
      last_recorded = k;
    }
    if (k == n_steps) break;

    // Integrate from t_k to t_{k+1}.
    const double t_next = static_cast<double>(k + 1) * dt;
    if (rk4) {
      step_signals(k + 1, t + 0.5 * dt, t_next, exo_mid, *exo_end);
      if (!sampled) {  // the midpoint's psi_d: the stages' own signals
        take_yaw(stages_take_packed ? simd::broadcast<T>(one_mid.reference[2])
                                    : exo_mid.reference[2],
                 &yaw_mid);
      }
    } else {
      advance_signals(k + 1);
      signals_at(false, t_next, *exo_end);
    }
    if (!sampled) take_yaw(exo_end->reference[2], yaw_end);
    State& x_next = *x_before;
    if (rk4 && sampled) {
      if constexpr (!Layout::paper_pieces) {
        // Between samples the law is held: no stage can fail.
        const auto held_rhs = [&](StagePoint point, const State& state, State& dx) {
          const Exo& exo = point == StagePoint::mid ? exo_mid : *exo_end;
          loop.template held_derivative<Layout>(exo, outputs, state, dx);
          return true;
        };
        rk4_step(held_rhs, x, k1, dt, workspace, x_next);
      }
    } else if (rk4) {
      stage_failed = false;
      // A batch's paper loop gets each stage's state unevaluated (integrator.hpp).
      using StageState = std::conditional_t<Layout::paper_pieces && !simd::kScalar<T>,
                                            StageStateOf<State>, State>;
      // `yaw`: attitude mode's psi_d rotation at the stage's time (kYaw).
      const auto stage_rhs = [&](const auto& exo, const YawRotationOf<T>* yaw,
                                 const StageState& state, State& dx) {
        const FailureOf<T> stage = [&] {
          if constexpr (kYaw) {
            return loop.template derivative<Layout>(exo, sensor, state, dx, stage_outputs, yaw);
          } else {
            return loop.template derivative<Layout>(exo, sensor, state, dx, stage_outputs);
          }
        }();
        if constexpr (simd::kScalar<T>) {
          stage_failure[0] = stage;  // the message reads stage_outputs
          return stage == ControlFailure::none;
        } else {
          if (stage.any()) {
            for (std::size_t j = 0; j < count; ++j) {
              if (stage_failure[j] == ControlFailure::none && stage.at(j) != ControlFailure::none) {
                stage_failure[j] = stage.at(j);
                stage_law[j] = lane_of(stage_outputs, j);
                stage_failed = true;
              }
            }
          }
          return true;  // the lanes that failed are finished after the step
        }
      };
      // The stages' signals: the lanes' (mid, end), or the packed ones of all lanes.
      const auto rhs_of = [&](const auto& mid, const auto& end) {
        return [&stage_rhs, at_mid = &mid, at_end = &end, yaw_at_mid = &yaw_mid,
                yaw_at_end = yaw_end](StagePoint point, const StageState& state, State& dx) {
          const bool midpoint = point == StagePoint::mid;
          return stage_rhs(midpoint ? *at_mid : *at_end, midpoint ? yaw_at_mid : yaw_at_end,
                           state, dx);
        };
      };
      bool completed;
      if constexpr (simd::kScalar<T>) {
        // A single run's stages read exo_mid and exo_end where they are: with
        // rhs_of's closure, attitude mode with rotors ran 7 % slower in wall time
        // at the same instructions (hyperfine, 91.0 against 85.4 ms).
        const auto rhs = [&](StagePoint point, const StageState& state, State& dx) {
          return stage_rhs(point == StagePoint::mid ? exo_mid : *exo_end, nullptr, state, dx);
        };
        completed = rk4_step(rhs, x, k1, dt, workspace, x_next);
      } else {
        // A batch's stages with the right-hand side inlined (flatten): the call's
        // entry and exit were 28 of a 4-lane evaluation's 575 instructions. A
        // single run keeps the call.
        const auto flat = [](const auto& rhs) {
          return [rhs](StagePoint point, const StageState& state, State& dx)
                     __attribute__((flatten)) { return rhs(point, state, dx); };
        };
        const auto step_with = [&](const auto& mid, const auto& end) {
          return rk4_step(flat(rhs_of(mid, end)), x, k1, dt, workspace, x_next,
                          rk4_increment_summed);
        };
        completed = stages_take_packed ? step_with(one_mid, one_next)
                                       : step_with(exo_mid, *exo_end);
      }
      if constexpr (simd::kScalar<T>) {
        if (!completed) {
          diverge(0, x, run_support::diverged_in_step(t, k, stage_failure[0], stage_outputs));
          break;
        }
      } else if (stage_failed) {
        for (std::size_t j = 0; j < count; ++j) {
          if (running[j] && stage_failure[j] != ControlFailure::none) {
            diverge(j, x,
                    run_support::diverged_in_step(t, k, stage_failure[j], stage_law[j]));
          }
          stage_failure[j] = ControlFailure::none;
        }
        if (lanes_running == 0) break;
      }
    } else {
      euler_step(x, k1, dt, x_next);
    }

    // SPEC §5.3 on the new state: one reduction for the common case, sum |x_i|
    // <= bound. A rounded sum of non-negative terms is at least each term, and
    // a NaN or infinity fails the comparison: so it passes only where every
    // component is finite and within the bound. Where it does not pass, the
    // single run's check of the state decides (rare: sum |x_i| stays below 3e3
    // in every file of configs/).
    if constexpr (simd::kScalar<T>) {
      if (!(x_next.cwiseAbs().sum() <= kDivergenceBound)) {
        std::string problem = run_support::state_problem<Layout>(x_next.data());
        if (!problem.empty()) {
          diverge(0, x, run_support::diverged_state(t_next, k + 1, problem));
        }
      }
    } else {
      static_assert(Layout::size % 2 == 0);
      if (!summed) {  // Euler, or a sampled controller's RK4
#pragma GCC unroll 64
        for (std::size_t i = 0; i < Layout::size; ++i) add_to_abs_sum(abs_sum, i, x_next[i]);
      }
      summed = false;
      const T lane_total = abs_sum[0] + abs_sum[1];
      // One test of the lanes' masks rather than a compare and branch per lane.
      const bool all_within = simd::all_at_most(lane_total, kDivergenceBound);
      for (std::size_t j = 0; !all_within && j < count; ++j) {
        if (!running[j] || lane_total[j] <= kDivergenceBound) continue;
        const auto state = lane_of<Layout, T>(x_next, j);
        std::string problem = run_support::state_problem<Layout>(state.data());
        if (!problem.empty()) {
          diverge(j, x, run_support::diverged_state(t_next, k + 1, problem));
        }
      }
    }
    if (lanes_running == 0) break;
    std::swap(exo_start, exo_end);
    if constexpr (kYaw) std::swap(yaw_start, yaw_end);
    std::swap(x_now, x_before);
  }

  for (std::size_t j = 0; j < count; ++j) {
    if (running[j]) finish(j, RunStatus::completed, {});
  }
}

/// run_lanes on the layout of the scenarios' structure (one batch_key): the
/// command filter in attitude mode, the rotor speeds with a lag, the paper's
/// layouts where every piece LayoutOf's kPaperPieces fixes is at its default.
template <class T>
void run_on_its_layout(const Scenario* scenarios, std::size_t count, const RunOptions& options,
                       Recorder* const* recorders, RunResult* results) {
  const Scenario& first = scenarios[0];
  const bool lag = run_support::rotor_lag(first);
  if (run_support::command_filter(first)) {
    if (lag) {
      run_lanes<LayoutOf<true, true>, T>(scenarios, count, options, recorders, results);
    } else {
      run_lanes<LayoutOf<true, false>, T>(scenarios, count, options, recorders, results);
    }
  } else if (lag) {
    run_lanes<LayoutOf<false, true>, T>(scenarios, count, options, recorders, results);
  } else if (!run_support::paper_pieces(first)) {
    run_lanes<LayoutOf<false, false>, T>(scenarios, count, options, recorders, results);
  } else if (first.sensors.active()) {
    run_lanes<MeasuredLayout, T>(scenarios, count, options, recorders, results);
  } else {
    run_lanes<AugmentedLayout, T>(scenarios, count, options, recorders, results);
  }
}

}  // namespace quadsim::lockstep
