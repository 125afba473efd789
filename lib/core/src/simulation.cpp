#include "quadsim/core/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

#include "lockstep.hpp"
#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/exogenous.hpp"
#include "quadsim/core/integrator.hpp"
#include "quadsim/core/sensor.hpp"
#include "run_support.hpp"

namespace quadsim {

namespace {

using lockstep::kDivergenceBound;
using lockstep::kStopPollSteps;

template <class Layout>
std::string augmented_component_name(std::size_t index) {
  using L = Layout;
  const auto channel = [](std::size_t i) { return kChannelNames[i]; };
  if (index < L::position_estimate) {
    return fmt::format("{}{}", index % 2 == 0 ? "" : "d", channel(index / 2));
  }
  if (index < L::velocity_estimate) return fmt::format("{}_hat", channel(index - L::position_estimate));
  if (index < L::disturbance_estimate) {
    return fmt::format("d{}_hat", channel(index - L::velocity_estimate));
  }
  if (index < L::command_filter) {
    return fmt::format("disturbance_estimate.{}", channel(index - L::disturbance_estimate));
  }
  if (index < L::rotor_speed) {
    static constexpr std::array<std::string_view, 4> kFilterNames = {
        "command_filter.phi", "command_filter.dphi", "command_filter.theta",
        "command_filter.dtheta"};
    return std::string(kFilterNames[index - L::command_filter]);
  }
  return fmt::format("rotor_speed.w{}", index - L::rotor_speed + 1);
}

std::string describe(ControlFailure failure, const LoopOutputs& outputs) {
  switch (failure) {
    case ControlFailure::singular_attitude:
      return fmt::format("cos(phi) cos(theta) = {:.6g} <= {:g}: the attitude is singular, thrust "
                         "cannot be inverted",
                         outputs.attitude.cos_phi_cos_theta, kMinCosPhiCosTheta);
    case ControlFailure::zero_thrust:
      return fmt::format("|U1| = {:.6g} < {:g}: the thrust vanished, ux and uy cannot be inverted",
                         std::abs(outputs.control[kU1]), kMinThrust);
    case ControlFailure::none:
      break;
  }
  return "no failure";
}

/// Empty when the state is sane; otherwise what is wrong with it (SPEC §5.3).
template <class Layout>
std::string check_state(const StateOf<Layout>& x) {
  // Two vectorised reductions for the common case: the sum carries any NaN.
  if (x.cwiseAbs().maxCoeff() <= kDivergenceBound && std::isfinite(x.sum())) return {};
  for (std::size_t i = 0; i < Layout::size; ++i) {
    if (!std::isfinite(x[i])) {
      return fmt::format("state component {} = {} is not finite",
                         augmented_component_name<Layout>(i), x[i]);
    }
    if (std::abs(x[i]) > kDivergenceBound) {
      return fmt::format("|state component {}| = {:.6g} exceeds {:g}",
                         augmented_component_name<Layout>(i), std::abs(x[i]), kDivergenceBound);
    }
  }
  return {};
}

/// The observer values a sample reports: the state's, or the held ones that
/// computed a sampled controller's input (SPEC §13.3).
struct Estimates {
  PerChannel position{}, velocity{}, disturbance{};
};

template <class Layout>
Estimates estimates_of(const StateOf<Layout>& x) {
  Estimates out;
  for (std::size_t i = 0; i < kChannels; ++i) {
    out.position[i] = x[Layout::position_estimate + i];
    out.velocity[i] = x[Layout::velocity_estimate + i];
    out.disturbance[i] = x[Layout::disturbance_estimate + i];
  }
  return out;
}

/// The references the tracking errors and records use: the signals, with the
/// command filter's phi and theta in attitude mode (SPEC §13.1).
void apply_tilt_references(const TiltReferences& tilt, Exogenous& exo) {
  exo.reference[0] = tilt.phi.value;
  exo.reference_rate[0] = tilt.phi.rate;
  exo.reference_acceleration[0] = tilt.phi.acceleration;
  exo.reference[1] = tilt.theta.value;
  exo.reference_rate[1] = tilt.theta.rate;
  exo.reference_acceleration[1] = tilt.theta.acceleration;
}

/// Fills the full record of sample k from the state at t_k and what the law
/// computed there (or holds).
template <class Layout>
void fill_sample(long long k, double t, const StateOf<Layout>& x, const Exogenous& exo,
                 const LoopOutputs& law, const Estimates& estimates, const PlantView& view,
                 Sample& sample) {
  using L = Layout;
  sample.step = k;
  sample.time = t;
  for (std::size_t i = 0; i < kChannels; ++i) {
    sample.state[position_index(i)] = x[L::plant + position_index(i)];
    sample.state[velocity_index(i)] = x[L::plant + velocity_index(i)];
    sample.reference[3 * i] = exo.reference[i];
    sample.reference[3 * i + 1] = exo.reference_rate[i];
    sample.reference[3 * i + 2] = exo.reference_acceleration[i];
    sample.estimate[position_index(i)] = estimates.position[i];
    sample.estimate[velocity_index(i)] = estimates.velocity[i];
    sample.disturbance[i] = exo.disturbance[i];
    sample.disturbance_estimate[i] = estimates.disturbance[i];
    sample.sliding_surface[i] = law.sliding_surface[i];
  }
  sample.control = law.control;
  sample.lumped_disturbance = view.lumped_disturbance;
  sample.measurement = law.measurement;
  sample.rotor_speed = view.rotor_speed;
  sample.applied_control = view.applied;
}

/// The loop of SPEC §6 and §13.3 for a sampled controller, over one state layout:
/// measure -> (at a sample) observe and control -> integrate -> record.
template <class Layout>
RunResult run(const Scenario& scenario, const RunOptions& options, Recorder* recorder) {
  using State = StateOf<Layout>;
  const ClosedLoop loop(scenario);
  ExogenousSource signals(scenario);
  SensorModel sensor(scenario.sensors, scenario.seed);
  const double dt = scenario.simulation.dt;
  const long long n_steps = scenario.steps();
  const bool rk4 = scenario.simulation.integrator == IntegratorKind::rk4;
  const long long every = options.every < 1 ? 1 : options.every;
  const long long sample_steps = loop.sample_steps();
  constexpr bool attitude = Layout::has_command_filter;
  const bool rotors = !Layout::paper_pieces && scenario.rotors();
  // Without mismatch or rotors f - f_hat is exactly 0 and delta = d (SPEC §13.7).
  const bool lumped_is_disturbance = !rotors && scenario.controller.model.empty();
  if (!options.record) recorder = nullptr;

  RunResult result;
  MetricsAccumulator metrics(dt, lumped_is_disturbance);
  ActuatorMetricsAccumulator actuator_metrics(dt);
  Rk4Workspace<State> workspace;
  State k1;
  HeldSample held, previous_held;
  Exogenous exo_a, exo_b, exo_mid;
  Exogenous* exo_start = &exo_a;  // signals at t_k
  Exogenous* exo_end = &exo_b;    // signals at t_{k+1}
  Sample sample;
  PerChannel tracking_error{};
  long long last_recorded = -1;
  long long steps_to_record = 0;  // counts down to the next k that is a multiple of every
  long long steps_to_sample = 0;  // counts down to the next controller sample
  long long last_good = -1;  // last sample whose inputs were computed
  double last_good_time = 0.0;

  signals.at_step(*exo_start);
  sensor.draw();  // n_0, which y_0 and q_hat(0) use (SPEC §12.3)
  State x = loop.initial_state<Layout>(*exo_start, sensor);
  State previous_x = x;

  // What sample k records and scores besides the state: the references (the
  // filter's phi, theta in attitude mode), the applied inputs and delta.
  Exogenous tilted;
  const auto scored_signals = [&](const Exogenous& exo, const LoopOutputs& law) -> const Exogenous& {
    if constexpr (!attitude) return exo;
    tilted = exo;
    apply_tilt_references(law.tilt, tilted);
    return tilted;
  };
  const auto plant_view = [&](const State& state, const Exogenous& exo, const LoopOutputs& law,
                              PlantView& view) {
    if (lumped_is_disturbance) {
      view.applied = {law.control[kU1], law.control[kU2], law.control[kU3], law.control[kU4]};
      view.lumped_disturbance = exo.disturbance;
    } else {
      // The law is held from the last sample, not evaluated at this state.
      view = loop.plant_view<Layout>(exo, state, law, false);
    }
  };

  // On divergence, records the last good sample (if decimation skipped it) so that
  // the stored trajectory reaches the failure.
  const auto record_last_good = [&](const State& state_at_last_good) {
    if (recorder == nullptr || last_good < 0 || last_recorded == last_good) return;
    ExogenousSource replay(scenario);
    replay.seek(last_good);
    Exogenous exo;
    replay.at_step(exo);
    const LoopOutputs& replayed = previous_held.outputs;
    const Estimates estimates{previous_held.position_estimate, previous_held.velocity_estimate,
                              previous_held.disturbance_estimate};
    PlantView view;
    plant_view(state_at_last_good, exo, replayed, view);
    fill_sample<Layout>(last_good, last_good_time, state_at_last_good,
                        scored_signals(exo, replayed), replayed, estimates, view, sample);
    recorder->record(sample);
  };

  PlantView view;
  PerChannel d_hat;
  for (long long k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;  // t_k = k dt, never accumulated

    if (options.should_stop != nullptr && k % kStopPollSteps == 0 && options.should_stop()) {
      result.status = RunStatus::interrupted;
      result.status_detail = fmt::format("interrupted at t = {:.6g} s (step {})", t, k);
      break;
    }

    // Measure, observe, control at t_k: this is also RK4's first stage.
    const LoopOutputs* law = &held.outputs;
    ControlFailure failure = ControlFailure::none;
    if (steps_to_sample == 0) {
      if (k > 0) sensor.draw();  // one draw per sample
      previous_held = held;
      failure = loop.sample<Layout>(*exo_start, sensor, x, held);
      steps_to_sample = sample_steps;
    }
    --steps_to_sample;
    if (failure == ControlFailure::none) loop.held_derivative<Layout>(*exo_start, held.outputs, x, k1);
    if (failure != ControlFailure::none) {
      result.status = RunStatus::diverged;
      result.status_detail =
          fmt::format("diverged at t = {:.6g} s (step {}): {}", t, k, describe(failure, *law));
      record_last_good(previous_x);
      break;
    }
    last_good = k;
    last_good_time = t;

    // Record: metrics at full rate, trajectory every Nth sample and the last.
    for (std::size_t i = 0; i < kChannels; ++i) {
      tracking_error[i] = exo_start->reference[i] - x[Layout::plant + position_index(i)];
      d_hat[i] = held.disturbance_estimate[i];
    }
    if constexpr (attitude) {  // the filter's phi, theta (SPEC §13.1), without the copy
      tracking_error[0] = law->tilt.phi.value - x[Layout::plant + position_index(0)];
      tracking_error[1] = law->tilt.theta.value - x[Layout::plant + position_index(1)];
    }
    // With delta = d the metrics need no plant view, only the records do.
    if (lumped_is_disturbance) {
      metrics.add(t, tracking_error, exo_start->disturbance, d_hat, law->control);
    } else {
      plant_view(x, *exo_start, *law, view);
      metrics.add(t, tracking_error, exo_start->disturbance, d_hat, law->control,
                  view.lumped_disturbance);
    }
    if (rotors) actuator_metrics.add(loop.rotors().clamped(law->rotor_command), view.rotor_speed);
    // A countdown rather than k % every: a division a step costs more than the
    // recording it decides.
    const bool on_stride = steps_to_record == 0;
    steps_to_record = on_stride ? every - 1 : steps_to_record - 1;
    if (recorder != nullptr && (on_stride || k == n_steps)) {
      if (lumped_is_disturbance) plant_view(x, *exo_start, *law, view);
      const Estimates estimates{held.position_estimate, held.velocity_estimate,
                                held.disturbance_estimate};
      fill_sample<Layout>(k, t, x, scored_signals(*exo_start, *law), *law, estimates, view,
                          sample);
      recorder->record(sample);
      last_recorded = k;
    }
    if (k == n_steps) break;

    // Integrate from t_k to t_{k+1}.
    const double t_next = static_cast<double>(k + 1) * dt;
    if (rk4) signals.at_midpoint(exo_mid);
    signals.advance();
    signals.at_step(*exo_end);
    previous_x = x;
    if (rk4) {
      // Between samples the law is held: no stage can fail.
      const auto rhs = [&](StagePoint point, const State& state, State& dx) {
        const Exogenous& exo = point == StagePoint::mid ? exo_mid : *exo_end;
        loop.held_derivative<Layout>(exo, held.outputs, state, dx);
        return true;
      };
      rk4_step(rhs, x, k1, dt, workspace);
    } else {
      euler_step(x, k1, dt);
    }

    if (std::string problem = check_state<Layout>(x); !problem.empty()) {
      result.status = RunStatus::diverged;
      result.status_detail =
          fmt::format("diverged at t = {:.6g} s (step {}): {}", t_next, k + 1, problem);
      record_last_good(previous_x);
      break;
    }
    std::swap(exo_start, exo_end);
  }

  result.steps_completed = last_good < 0 ? 0 : last_good;
  result.end_time = last_good_time;
  result.metrics = metrics.finish();
  if (rotors) {
    result.metrics.has_actuators = true;
    result.metrics.actuators = actuator_metrics.finish();
  }
  return result;
}

}  // namespace

namespace run_support {

struct LanePieces {
  explicit LanePieces(const Scenario& scenario)
      : loop(scenario), signals(scenario), sensor(scenario.sensors, scenario.seed) {}
  ClosedLoop loop;
  ExogenousSource signals;
  SensorModel sensor;
};

LanePieces* make_lane_pieces(const Scenario& scenario) { return new LanePieces(scenario); }
void destroy(LanePieces* pieces) { delete pieces; }
const ClosedLoop& loop_of(const LanePieces& pieces) { return pieces.loop; }
ExogenousSource& signals_of(LanePieces& pieces) { return pieces.signals; }
SensorModel& sensor_of(LanePieces& pieces) { return pieces.sensor; }

bool paper_pieces(const Scenario& s) {
  return !s.attitude_mode() && !s.rotors() && s.observer.kind == ObserverKind::sto &&
         s.controller.model.empty() && s.sample_steps() == 0;
}

bool rotor_lag(const Scenario& s) { return s.rotors() && s.actuators.time_constant > 0.0; }
bool command_filter(const Scenario& s) { return s.attitude_mode(); }

std::string interrupted(double t, long long k) {
  return fmt::format("interrupted at t = {:.6g} s (step {})", t, k);
}

std::string diverged_in_law(double t, long long k, ControlFailure failure, const LoopOutputs& law) {
  return fmt::format("diverged at t = {:.6g} s (step {}): {}", t, k, describe(failure, law));
}

std::string diverged_in_step(double t, long long k, ControlFailure failure,
                             const LoopOutputs& stage) {
  return fmt::format("diverged at t = {:.6g} s (step {}, within the RK4 step that follows): {}",
                     t, k, describe(failure, stage));
}

std::string diverged_state(double t, long long k, const std::string& problem) {
  return fmt::format("diverged at t = {:.6g} s (step {}): {}", t, k, problem);
}

template <class Layout>
std::string state_problem(const double* x) {
  return check_state<Layout>(Eigen::Map<const StateOf<Layout>>(x));
}

template <class Layout>
void initial_state(const ClosedLoop& loop, const Exogenous& exo, const SensorModel& sensor,
                   double* x) {
  Eigen::Map<StateOf<Layout>> state(x);
  state = loop.initial_state<Layout>(exo, sensor);
}

template <class Layout>
void record(Recorder& recorder, long long k, double t, const double* x, const Exogenous& exo,
            const LoopOutputs& law, const PlantView& view) {
  const Eigen::Map<const StateOf<Layout>> state(x);
  Exogenous scored = exo;  // the filter's phi, theta in attitude mode (SPEC §13.1)
  if constexpr (Layout::has_command_filter) apply_tilt_references(law.tilt, scored);
  Sample sample;
  fill_sample<Layout>(k, t, state, scored, law, estimates_of<Layout>(state), view, sample);
  recorder.record(sample);
}

template <class Layout>
void record_replayed(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                     const SensorModel& sensor, const double* x, long long k, double t) {
  ExogenousSource replay(scenario);
  replay.seek(k);
  Exogenous exo;
  replay.at_step(exo);
  const StateOf<Layout> state = Eigen::Map<const StateOf<Layout>>(x);
  StateOf<Layout> unused;
  LoopOutputs replayed;
  loop.derivative<Layout>(exo, sensor, state, unused, replayed);
  PlantView view;
  if (Layout::paper_pieces || (scenario.controller.model.empty() && !scenario.rotors())) {
    view.applied = {replayed.control[kU1], replayed.control[kU2], replayed.control[kU3],
                    replayed.control[kU4]};
    view.lumped_disturbance = exo.disturbance;
  } else {
    view = loop.plant_view<Layout>(exo, state, replayed, true);
  }
  record<Layout>(recorder, k, t, x, exo, replayed, view);
}

#define QUADSIM_INSTANTIATE_SUPPORT(Layout)                                                  \
  template std::string state_problem<Layout>(const double*);                                \
  template void initial_state<Layout>(const ClosedLoop&, const Exogenous&, const SensorModel&, \
                                      double*);                                             \
  template void record<Layout>(Recorder&, long long, double, const double*, const Exogenous&, \
                               const LoopOutputs&, const PlantView&);                       \
  template void record_replayed<Layout>(Recorder&, const Scenario&, const ClosedLoop&,       \
                                        const SensorModel&, const double*, long long, double);
QUADSIM_INSTANTIATE_SUPPORT(AugmentedLayout)
QUADSIM_INSTANTIATE_SUPPORT(MeasuredLayout)
using GeneralLayout = LayoutOf<false, false>;  // the macro takes no comma
using RotorLagLayout = LayoutOf<false, true>;
using AttitudeLayout = LayoutOf<true, false>;
using AttitudeRotorLagLayout = LayoutOf<true, true>;
QUADSIM_INSTANTIATE_SUPPORT(GeneralLayout)
QUADSIM_INSTANTIATE_SUPPORT(RotorLagLayout)
QUADSIM_INSTANTIATE_SUPPORT(AttitudeLayout)
QUADSIM_INSTANTIATE_SUPPORT(AttitudeRotorLagLayout)
#undef QUADSIM_INSTANTIATE_SUPPORT

}  // namespace run_support

RunResult simulate(const Scenario& scenario, const RunOptions& options, Recorder* recorder) {
  // Sampled control: the loop of one scenario.
  if (scenario.sample_steps() > 0) {
    const bool filter = scenario.attitude_mode();
    const bool lag = run_support::rotor_lag(scenario);
    if (filter && lag) return run<LayoutOf<true, true>>(scenario, options, recorder);
    if (filter) return run<LayoutOf<true, false>>(scenario, options, recorder);
    if (lag) return run<LayoutOf<false, true>>(scenario, options, recorder);
    return run<LayoutOf<false, false>>(scenario, options, recorder);
  }
  // Continuous control: the lockstep loop of one lane.
  RunResult result;
  Recorder* const recorders[1] = {recorder};
  lockstep::run_on_its_layout<double>(&scenario, 1, options, recorders, &result);
  return result;
}

}  // namespace quadsim
