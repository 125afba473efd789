#include "quadsim/core/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

#include "lockstep.hpp"
#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/exogenous.hpp"
#include "quadsim/core/sensor.hpp"
#include "run_support.hpp"

namespace quadsim {

namespace {

using lockstep::kDivergenceBound;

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

template <class Layout>
ObserverEstimates estimates_of(const StateOf<Layout>& x) {
  ObserverEstimates out;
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
                 const LoopOutputs& law, const ObserverEstimates& estimates, const PlantView& view,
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

// SPEC §5.3: the first component that is not finite or beyond the bound (the
// loop calls this where its two reductions did not pass, lockstep.hpp).
template <class Layout>
std::string state_problem(const double* x) {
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

template <class Layout>
void initial_state(const ClosedLoop& loop, const Exogenous& exo, const SensorModel& sensor,
                   double* x) {
  Eigen::Map<StateOf<Layout>> state(x);
  state = loop.initial_state<Layout>(exo, sensor);
}

template <class Layout>
void record(Recorder& recorder, long long k, double t, const double* x, const Exogenous& exo,
            const LoopOutputs& law, const PlantView& view, const ObserverEstimates* held) {
  const Eigen::Map<const StateOf<Layout>> state(x);
  Exogenous scored = exo;  // the filter's phi, theta in attitude mode (SPEC §13.1)
  if constexpr (Layout::has_command_filter) apply_tilt_references(law.tilt, scored);
  Sample sample;
  fill_sample<Layout>(k, t, state, scored, law,
                      held != nullptr ? *held : estimates_of<Layout>(state), view, sample);
  recorder.record(sample);
}

namespace {

/// Records sample k (state x at t_k) again: the scenario's signals at t_k, and
/// the law the loop had there (`law_at_x`: computed at x itself, else held).
template <class Layout>
void record_again(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                  const double* x, long long k, double t, const Exogenous& exo,
                  const LoopOutputs& law, bool law_at_x, const ObserverEstimates* held) {
  PlantView view;
  if (Layout::paper_pieces || (scenario.controller.model.empty() && !scenario.rotors())) {
    view.applied = {law.control[kU1], law.control[kU2], law.control[kU3], law.control[kU4]};
    view.lumped_disturbance = exo.disturbance;
  } else {
    view = loop.plant_view<Layout>(exo, Eigen::Map<const StateOf<Layout>>(x), law, law_at_x);
  }
  record<Layout>(recorder, k, t, x, exo, law, view, held);
}

Exogenous signals_at(const Scenario& scenario, long long k) {
  ExogenousSource replay(scenario);
  replay.seek(k);
  Exogenous exo;
  replay.at_step(exo);
  return exo;
}

}  // namespace

template <class Layout>
void record_replayed(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                     const SensorModel& sensor, const double* x, long long k, double t) {
  const Exogenous exo = signals_at(scenario, k);
  const StateOf<Layout> state = Eigen::Map<const StateOf<Layout>>(x);
  StateOf<Layout> unused;
  LoopOutputs replayed;
  loop.derivative<Layout>(exo, sensor, state, unused, replayed);
  record_again<Layout>(recorder, scenario, loop, x, k, t, exo, replayed, true, nullptr);
}

template <class Layout>
void record_held(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                 const double* x, long long k, double t, const HeldSample& held) {
  record_again<Layout>(recorder, scenario, loop, x, k, t, signals_at(scenario, k), held.outputs,
                       false, &held.estimates);
}

#define QUADSIM_INSTANTIATE_SUPPORT(Layout)                                                  \
  template std::string state_problem<Layout>(const double*);                                \
  template void initial_state<Layout>(const ClosedLoop&, const Exogenous&, const SensorModel&, \
                                      double*);                                             \
  template void record<Layout>(Recorder&, long long, double, const double*, const Exogenous&, \
                               const LoopOutputs&, const PlantView&, const ObserverEstimates*); \
  template void record_replayed<Layout>(Recorder&, const Scenario&, const ClosedLoop&,       \
                                        const SensorModel&, const double*, long long, double); \
  template void record_held<Layout>(Recorder&, const Scenario&, const ClosedLoop&,           \
                                    const double*, long long, double, const HeldSample&);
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
  // The lockstep loop of one lane.
  RunResult result;
  Recorder* const recorders[1] = {recorder};
  lockstep::run_on_its_layout<double>(&scenario, 1, options, recorders, &result);
  return result;
}

}  // namespace quadsim
