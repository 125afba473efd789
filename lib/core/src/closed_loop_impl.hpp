// The closed loop's definitions, over T (closed_loop.hpp): closed_loop.cpp
// instantiates them for single runs, batch_lanes.cpp for each lane type.
#pragma once

#include "quadsim/core/closed_loop.hpp"

namespace quadsim {

namespace loop_detail {

/// The augmented state's channel blocks, read once per evaluation.
template <class Layout, class T, class State>
[[gnu::always_inline]] inline ChannelBlocksOf<T> read_channels(const State& x) {
  ChannelBlocksOf<T> out;
  for (std::size_t i = 0; i < kChannels; ++i) {
    out.q[i] = x[Layout::plant + position_index(i)];
    out.v[i] = x[Layout::plant + velocity_index(i)];
    out.q_hat[i] = x[Layout::position_estimate + i];
    out.v_hat[i] = x[Layout::velocity_estimate + i];
    out.d_hat[i] = x[Layout::disturbance_estimate + i];
  }
  return out;
}

template <class T>
[[gnu::always_inline]] inline MixedInputsOf<T> mixed_part(const InputsOf<T>& u) {
  return {u[kU1], u[kU2], u[kU3], u[kU4]};
}

template <class Layout, class T>
[[gnu::always_inline]] inline FilterStateOf<T> filter_state(const StateOf<Layout, T>& x,
                                                           std::size_t angle) {
  return {x[Layout::command_filter + 2 * angle], x[Layout::command_filter + 2 * angle + 1]};
}

/// Two components of dx at out[0], out[1]: one store in a single run, as the
/// integrator loads them (simd.hpp).
template <class T>
[[gnu::always_inline]] inline void store_pair(T* out, T first, T second) {
  if constexpr (simd::kScalar<T>) {
    simd::store(out, simd::Double2{first, second});
  } else {
    out[0] = first;
    out[1] = second;
  }
}

/// `value` in every lane of a mask.
template <class T>
[[gnu::always_inline]] inline simd::MaskOf<T> mask_of(bool value) {
  if constexpr (simd::kScalar<T>) {
    return value;
  } else {
    return simd::MaskOf<T>{} - std::int64_t{value};  // all ones where set
  }
}

}  // namespace loop_detail

template <class T>
ClosedLoopOf<T>::ClosedLoopOf(const Scenario& scenario)
  requires simd::kScalar<T>
    : scenario_(scenario),
      plant_model_(VehicleModel::from_config(scenario.vehicle)),
      control_model_(
          VehicleModel::from_config(scenario.controller.model.applied_to(scenario.vehicle))),
      controller_(scenario.controller, control_model_),
      command_filter_(scenario.controller.command_filter_omega),
      max_tilt_(scenario.controller.max_tilt),
      rotors_(scenario.actuators),
      feedback_observer_(scenario.controller.feedback == Feedback::observer),
      eso_(scenario.observer.kind == ObserverKind::eso),
      rotors_on_(scenario.rotors()),
      sample_steps_(scenario.sample_steps()),
      sample_time_(scenario.controller.sample_time),
      step_over_tau_(scenario.controller.sample_time / scenario.observer.filter_tau) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    observer_gains_[i] = {scenario.observer.lambda[i], scenario.observer.alpha[i],
                          1.0 / scenario.observer.filter_tau};
    eso_gains_[i] = EsoGains::from_bandwidth(scenario.observer.bandwidth[i]);
  }
}

template <class T>
template <class Kind, class Tilt, class ExoIn>
inline FailureOf<T> ClosedLoopOf<T>::compute_law(const PerChannelOf<T>& y,
                                                 const PerChannelOf<T>& v_bar,
                                                 const PerChannelOf<T>& d_hat, const ExoIn& exo,
                                                 Outputs& outputs, Tilt&& tilt,
                                                 CouplingTermsOf<T>* coupling) const {
  if constexpr (std::is_same_v<Kind, SwitchingAtRunTime>) {
    return controller_.compute(y, v_bar, d_hat, exo, outputs.attitude.cos_phi_cos_theta,
                               outputs.control, outputs.sliding_surface, tilt);
  } else {
    return controller_.template compute_with<Kind::value, Kind::papers_method>(
        y, v_bar, d_hat, exo, outputs.attitude.cos_phi_cos_theta, outputs.control,
        outputs.sliding_surface, tilt, coupling);
  }
}

template <class T>
template <class Layout, class Kind, class State, class ExoIn>
inline FailureOf<T> ClosedLoopOf<T>::evaluate_law(const ExoIn& exo, const Sensor& sensor,
                                                  const ChannelBlocksOf<T>& blocks, const State& x,
                                                  Outputs& outputs,
                                                  const YawRotationOf<T>* stage_yaw,
                                                  CouplingTermsOf<T>* coupling) const {
  using namespace loop_detail;
  // The law sees y where SPEC §5 writes q (SPEC §12.3); `measurement` is only
  // written with a sensor (the paper's loop saves the copy).
  if (sensor_on<Layout>(sensor)) outputs.measurement = sensor.measure(blocks.q);
  const PerChannelOf<T>& y = sensor_on<Layout>(sensor) ? outputs.measurement : blocks.q;
  // Attitude mode: psi_d's cos and sin, which turn ux, uy into the tilt: a single
  // run's in the lane that y's phi, theta, psi leave free, a batch's the loop's
  // (taken once per stage time).
  YawRotationOf<T> yaw;
  if constexpr (Layout::has_command_filter && simd::kScalar<T>) {
    const SinCos4 trig = sin_cos({y[0], y[1], y[2], exo.reference[2]});
    outputs.attitude = attitude_terms(trig);
    yaw = {trig.cos[3], trig.sin[3]};
  } else if constexpr (Layout::has_command_filter) {  // a batch: each angle in all lanes
    const SinCosOf<T> phi = sin_cos(y[0]), theta = sin_cos(y[1]), psi = sin_cos(y[2]);
    outputs.attitude = attitude_terms(phi.sin, theta.sin, psi.sin, phi.cos, theta.cos, psi.cos);
    yaw = *stage_yaw;
  } else {  // the direction is not used: one store, not three, on the paper's path
    outputs.attitude.cos_phi_cos_theta = attitude_terms<false>(y).cos_phi_cos_theta;
  }
  // The sign law's batch selects v_bar value by value (v_hat itself for the
  // paper's method): a reference to one of the blocks takes their address and
  // keeps all 30 in memory (docs/performance.md). Elsewhere the reference costs
  // fewer instructions (callgrind: the single run, attitude mode's batch).
  constexpr bool kByValue = !std::is_same_v<Kind, SwitchingAtRunTime>;
  PerChannelOf<T> selected;
  if constexpr (Kind::papers_method) {  // observer feedback in every lane
    selected = blocks.v_hat;
  } else if constexpr (kByValue) {
    const simd::MaskOf<T> observed = mask_of<T>(feedback_observer_);
    for (std::size_t i = 0; i < kChannels; ++i) {
      selected[i] = simd::select<T>(observed, blocks.v_hat[i], blocks.v[i]);
    }
  }
  const PerChannelOf<T>& v_bar =
      kByValue ? selected : (feedback_observer_ ? blocks.v_hat : blocks.v);

  FailureOf<T> failure{};
  if constexpr (Layout::has_command_filter) {
    // SPEC §5.4, §13.1: ux, uy -> phi_c, theta_c -> the filter's r, dr, ddr.
    const auto tilt = [&](T ux, T uy, TiltReferencesOf<T>& references)
                          __attribute__((always_inline)) {
      outputs.tilt_command = tilt_command<T>(ux, uy, yaw, max_tilt_);
      const FilterStateOf<T> phi = filter_state<Layout, T>(x, 0);
      const FilterStateOf<T> theta = filter_state<Layout, T>(x, 1);
      references.phi = {phi.value, phi.rate,
                        command_filter_.acceleration(phi, outputs.tilt_command.phi)};
      references.theta = {theta.value, theta.rate,
                          command_filter_.acceleration(theta, outputs.tilt_command.theta)};
      outputs.tilt = references;
    };
    failure = compute_law<Kind>(y, v_bar, blocks.d_hat, exo, outputs, tilt, coupling);
  } else {
    failure = compute_law<Kind>(y, v_bar, blocks.d_hat, exo, outputs, SignalTiltReferences{},
                                coupling);
  }
  return failure;
}

template <class T>
template <class Layout>
inline void ClosedLoopOf<T>::command_rotors(Outputs& outputs) const {
  if (rotors_on<Layout>()) {
    rotors_.command(loop_detail::mixed_part(outputs.control), outputs.rotor_command);
  }
}

template <class T>
template <class Layout, class State>
RotorValuesOf<T> ClosedLoopOf<T>::rotor_speeds(const State& x, const Outputs& law) const {
  if constexpr (Layout::has_rotor_lag) {
    RotorValuesOf<T> speed;
    for (std::size_t i = 0; i < kRotors; ++i) speed[i] = x[Layout::rotor_speed + i];
    return speed;
  } else {
    return law.rotor_command.speed;  // tau_m = 0: omega = omega_c
  }
}

template <class T>
template <class Layout, class State>
inline MixedInputsOf<T> ClosedLoopOf<T>::applied_inputs(const State& x, const Outputs& law) const {
  if (!rotors_on<Layout>()) return loop_detail::mixed_part(law.control);
  return rotors_.applied(rotor_speeds<Layout>(x, law));
}

template <class T>
template <class Layout>
inline PerChannelOf<T> ClosedLoopOf<T>::plant_acceleration(const PerChannelOf<T>& v,
                                                           const AttitudeTermsOf<T>& attitude,
                                                           const MixedInputsOf<T>& applied,
                                                           const InputsOf<T>& law) const {
  if (!rotors_on<Layout>() && !Layout::has_command_filter) {
    return plant_model_.nominal_acceleration(v, law, attitude.cos_phi_cos_theta);
  }
  InputsOf<T> u = {applied[0], applied[1], applied[2], applied[3], law[kUx], law[kUy]};
  if constexpr (Layout::has_command_filter) {  // single runs (attitude mode)
    u[kUx] = attitude.direction.x;
    u[kUy] = attitude.direction.y;
  }
  return plant_model_.nominal_acceleration(v, u, attitude.cos_phi_cos_theta);
}

template <class T>
template <class Layout>
inline PerChannelOf<T> ClosedLoopOf<T>::model_acceleration(const PerChannelOf<T>& v,
                                                           const InputsOf<T>& u,
                                                           const AttitudeTermsOf<T>& attitude) const {
  const VehicleModelOf<T>& model = observer_model<Layout>();
  if constexpr (!Layout::has_command_filter) {
    return model.nominal_acceleration(v, u, attitude.cos_phi_cos_theta);
  } else {
    InputsOf<T> with_direction = u;
    with_direction[kUx] = attitude.direction.x;
    with_direction[kUy] = attitude.direction.y;
    return model.nominal_acceleration(v, with_direction, attitude.cos_phi_cos_theta);
  }
}

template <class T>
template <class Layout>
StateOf<Layout, T> ClosedLoopOf<T>::initial_state(const Exo& exo, const Sensor& sensor) const {
  using namespace loop_detail;
  static_assert(simd::kScalar<T>, "a batch starts from its lanes' single-run x(0)");
  StateOf<Layout> x = StateOf<Layout>::Zero();
  for (std::size_t i = 0; i < kPlantStates; ++i) x[Layout::plant + i] = scenario_.initial_state[i];
  // q_hat(0) = y_0 or 0; v_hat(0) = 0; d_hat(0) = 0 (SPEC §3, §12.3).
  if (scenario_.observer.initial == ObserverInitial::measured) {
    const PerChannel q0 = read_channels<Layout, T>(x).q;
    const PerChannel y0 = sensor_on<Layout>(sensor) ? sensor.measure(q0) : q0;
    for (std::size_t i = 0; i < kChannels; ++i) x[Layout::position_estimate + i] = y0[i];
  }
  LoopOutputs outputs;
  if constexpr (Layout::has_command_filter) {
    // a_f(0) = a_c(0), da_f(0) = 0 (SPEC §13.1); a_c does not depend on the filter.
    evaluate_law<Layout, SwitchingAtRunTime>(exo, sensor, read_channels<Layout, T>(x), x, outputs,
                                             nullptr);
    x[Layout::command_filter] = outputs.tilt_command.phi;
    x[Layout::command_filter + 2] = outputs.tilt_command.theta;
  }
  if constexpr (Layout::has_rotor_lag) {
    // omega(0) = omega_c(0) (SPEC §13.2).
    evaluate_law<Layout, SwitchingAtRunTime>(exo, sensor, read_channels<Layout, T>(x), x, outputs,
                                             nullptr);
    command_rotors<Layout>(outputs);
    for (std::size_t i = 0; i < kRotors; ++i) {
      x[Layout::rotor_speed + i] = outputs.rotor_command.speed[i];
    }
  }
  return x;
}

template <class T>
template <class Layout, class State, class ExoIn>
FailureOf<T> ClosedLoopOf<T>::derivative(const ExoIn& exo, const Sensor& sensor, const State& x,
                                         StateOf<Layout, T>& dx, Outputs& outputs,
                                         const YawRotationOf<T>* yaw) const {
  // A batch's paper loop with the sign law has a right-hand side of its own:
  // with the law's switch the three laws shared one read of the blocks, which
  // the tanh and sat laws' loop over channel pairs indexes at run time, and
  // so kept in memory for the sign law too (docs/performance.md). The rest
  // keep the law's switch (specialised, case 3's single run took 1.2 M
  // instructions more, attitude mode's 4-lane stage 3 % more: callgrind; the
  // tanh law's 8-lane step 6 % more). The paper's method in every lane (observer
  // feedback and compensation) has one of its own besides (FixedLaw).
  if constexpr (!simd::kScalar<T> && Layout::paper_pieces) {
    if (controller_.switching() == Switching::sign) {
      if (papers_method_) {
        return derivative_as<Layout, FixedLaw<Switching::sign, /*kPapersMethod=*/true>>(
            exo, sensor, x, dx, outputs, yaw);
      }
      return derivative_as<Layout, FixedLaw<Switching::sign>>(exo, sensor, x, dx, outputs, yaw);
    }
  }
  return derivative_as<Layout, SwitchingAtRunTime>(exo, sensor, x, dx, outputs, yaw);
}

template <class T>
template <class Layout, class Kind, class State, class ExoIn>
inline FailureOf<T> ClosedLoopOf<T>::derivative_as(const ExoIn& exo, const Sensor& sensor,
                                                   const State& x, StateOf<Layout, T>& dx,
                                                   Outputs& outputs,
                                                   const YawRotationOf<T>* yaw) const {
  using namespace loop_detail;
  using L = Layout;
  const ChannelBlocksOf<T> c = read_channels<Layout, T>(x);
  CouplingTermsOf<T> law_coupling;  // Kind::papers_method: the law's, of v_hat
  const FailureOf<T> failure = evaluate_law<Layout, Kind>(
      exo, sensor, c, x, outputs, yaw, Kind::papers_method ? &law_coupling : nullptr);
  // A single run stops at a failure; a batch's failed lanes compute on, unused.
  if constexpr (simd::kScalar<T>) {
    if (failure != ControlFailure::none) return failure;
  }
  // With a lag the rotor command only sets d omega: it comes last, below. Its
  // square roots end the loop's longest chain (they wait for U2, U3); here, in the
  // middle of the evaluation, they held up what follows (docs/performance.md).
  if constexpr (!L::has_rotor_lag) command_rotors<Layout>(outputs);

  // Plant (SPEC §2): dq = v, dv = f(q, v, U) + d, on the true attitude.
  // Without a sensor y = q: the law's attitude terms are the plant's.
  const bool measured = sensor_on<Layout>(sensor);
  const AttitudeTermsOf<T> plant_attitude =
      measured ? attitude_terms<L::has_command_filter>(c.q) : outputs.attitude;
  if constexpr (!L::paper_pieces) outputs.true_attitude = plant_attitude;  // for plant_view
  const MixedInputsOf<T> applied = applied_inputs<Layout>(x, outputs);
  const PerChannelOf<T> f_true =
      plant_acceleration<Layout>(c.v, plant_attitude, applied, outputs.control);
  // Observer (SPEC §3, §13.5) on y, with the model's f(y, v_hat, u_c).
  const PerChannelOf<T>& y = measured ? outputs.measurement : c.q;
  const PerChannelOf<T> f_observer = [&] {
    if constexpr (Kind::papers_method) {
      static_assert(Layout::paper_pieces);
      return observer_model<Layout>().nominal_acceleration(law_coupling, outputs.control,
                                                           outputs.attitude.cos_phi_cos_theta);
    } else {
      return model_acceleration<Layout>(c.v_hat, outputs.control, outputs.attitude);
    }
  }();
  // One loop per observer kind, so that the channels' loop has no branch. dx is
  // written two components a store, as the integrator loads it (simd.hpp).
  T* const out = dx.data();
  static_assert(kChannels % 2 == 0);
  const auto rows = [&](auto observer_rates) {
    for (std::size_t i = 0; i < kChannels; i += 2) {
      store_pair(out + L::plant + position_index(i), c.v[i],
                 f_true[i] + simd::lanes_of<T>(exo.disturbance[i]));
      store_pair(out + L::plant + position_index(i + 1), c.v[i + 1],
                 f_true[i + 1] + simd::lanes_of<T>(exo.disturbance[i + 1]));
      const ObserverRatesOf<T> rates = observer_rates(i), next = observer_rates(i + 1);
      store_pair(out + L::position_estimate + i, rates.position_estimate,
                 next.position_estimate);
      store_pair(out + L::velocity_estimate + i, rates.velocity_estimate,
                 next.velocity_estimate);
      store_pair(out + L::disturbance_estimate + i, rates.disturbance_estimate,
                 next.disturbance_estimate);
    }
  };
  const auto super_twisting = [&] {
    rows([&](std::size_t i) {
      return super_twisting_rates(observer_gains_[i], y[i], c.q_hat[i], c.v_hat[i], c.d_hat[i],
                                  f_observer[i]);
    });
  };
  if (eso_on<Layout>()) {
    rows([&](std::size_t i) {
      return extended_state_rates(eso_gains_[i], y[i], c.q_hat[i], c.v_hat[i], c.d_hat[i],
                                  f_observer[i]);
    });
  } else {
    super_twisting();
  }
  if constexpr (L::has_command_filter) {  // SPEC §13.1
    store_pair(out + L::command_filter, x[L::command_filter + 1], outputs.tilt.phi.acceleration);
    store_pair(out + L::command_filter + 2, x[L::command_filter + 3],
               outputs.tilt.theta.acceleration);
  }
  if constexpr (L::has_rotor_lag) {  // SPEC §13.2
    command_rotors<Layout>(outputs);
    const RotorValuesOf<T> rate =
        rotors_.lag_rate(outputs.rotor_command.speed, rotor_speeds<L>(x, outputs));
    store_pair(out + L::rotor_speed, rate[0], rate[1]);
    store_pair(out + L::rotor_speed + 2, rate[2], rate[3]);
  }
  return failure;  // none in a single run, which returned at a failure above
}

template <class T>
template <class Layout>
FailureOf<T> ClosedLoopOf<T>::sample(const Exo& exo, const Sensor& sensor, StateOf<Layout, T>& x,
                                     HeldSampleOf<T>& held, const YawRotationOf<T>* yaw) const {
  using namespace loop_detail;
  using L = Layout;
  const ChannelBlocksOf<T> c = read_channels<Layout, T>(x);
  Outputs& law = held.outputs;
  const FailureOf<T> failure =
      evaluate_law<Layout, SwitchingAtRunTime>(exo, sensor, c, x, law, yaw);
  // A single run stops at a failure; a batch's failed lanes compute on, unused.
  if constexpr (simd::kScalar<T>) {
    if (failure != ControlFailure::none) return failure;
  }
  command_rotors<Layout>(law);
  held.estimates = {c.q_hat, c.v_hat, c.d_hat};

  // Forward Euler over Ts with u_j (SPEC §13.3).
  if (!sensor_on<Layout>(sensor)) law.measurement = c.q;
  const PerChannelOf<T> f_observer =
      model_acceleration<Layout>(c.v_hat, law.control, law.attitude);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const ChannelEstimateOf<T> now{c.q_hat[i], c.v_hat[i], c.d_hat[i]};
    const ChannelEstimateOf<T> next =
        eso_on<Layout>()
            ? extended_state_sample_step<T>(eso_gains_[i], sample_time_, law.measurement[i], now,
                                            f_observer[i])
            : super_twisting_sample_step<T>(observer_gains_[i], step_over_tau_, sample_time_,
                                            law.measurement[i], now, f_observer[i]);
    x[L::position_estimate + i] = next.position;
    x[L::velocity_estimate + i] = next.velocity;
    x[L::disturbance_estimate + i] = next.disturbance;
  }
  if constexpr (L::has_command_filter) {  // the exact ZOH step (SPEC §13.3)
    const FilterStateOf<T> phi = command_filter_.zero_order_hold_step(
        filter_state<Layout, T>(x, 0), law.tilt_command.phi, sample_time_);
    const FilterStateOf<T> theta = command_filter_.zero_order_hold_step(
        filter_state<Layout, T>(x, 1), law.tilt_command.theta, sample_time_);
    x[L::command_filter] = phi.value;
    x[L::command_filter + 1] = phi.rate;
    x[L::command_filter + 2] = theta.value;
    x[L::command_filter + 3] = theta.rate;
  }
  return failure;  // none in a single run, which returned at a failure above
}

template <class T>
template <class Layout>
void ClosedLoopOf<T>::held_derivative(const Exo& exo, const Outputs& held,
                                      const StateOf<Layout, T>& x, StateOf<Layout, T>& dx) const {
  using namespace loop_detail;
  using L = Layout;
  const ChannelBlocksOf<T> c = read_channels<Layout, T>(x);
  const PerChannelOf<T> f_true =
      plant_acceleration<Layout>(c.v, attitude_terms<L::has_command_filter>(c.q),
                                 applied_inputs<Layout>(x, held), held.control);
  dx.setZero();  // the observer and the filter are stepped at the samples
  for (std::size_t i = 0; i < kChannels; ++i) {
    dx[L::plant + position_index(i)] = c.v[i];
    dx[L::plant + velocity_index(i)] = f_true[i] + exo.disturbance[i];
  }
  if constexpr (L::has_rotor_lag) {  // the rotor lag stays continuous
    const RotorValuesOf<T> rate =
        rotors_.lag_rate(held.rotor_command.speed, rotor_speeds<L>(x, held));
    for (std::size_t i = 0; i < kRotors; ++i) dx[L::rotor_speed + i] = rate[i];
  }
}

template <class T>
template <class Layout>
PlantViewOf<T> ClosedLoopOf<T>::plant_view(const Exo& exo, const StateOf<Layout, T>& x,
                                           const Outputs& law, bool law_at_x) const {
  using namespace loop_detail;
  PlantViewOf<T> view;
  view.applied = applied_inputs<Layout>(x, law);
  if (rotors_on<Layout>()) view.rotor_speed = rotor_speeds<Layout>(x, law);
  // delta = d + (f - f_hat) at the true state (SPEC §13.7): f the plant's with the
  // applied inputs, f_hat the model's with the commanded ones.
  const ChannelBlocksOf<T> c = read_channels<Layout, T>(x);
  const AttitudeTermsOf<T> true_attitude =
      law_at_x && !Layout::paper_pieces ? law.true_attitude
                                        : attitude_terms<Layout::has_command_filter>(c.q);
  const PerChannelOf<T> f_plant =
      plant_acceleration<Layout>(c.v, true_attitude, view.applied, law.control);
  const PerChannelOf<T> f_model = model_acceleration<Layout>(c.v, law.control, true_attitude);
  for (std::size_t i = 0; i < kChannels; ++i) {
    view.lumped_disturbance[i] = exo.disturbance[i] + (f_plant[i] - f_model[i]);
  }
  return view;
}

}  // namespace quadsim
