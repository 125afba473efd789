#include "quadsim/core/closed_loop.hpp"

#include <cmath>

namespace quadsim {

ClosedLoop::ClosedLoop(const Scenario& scenario)
    : scenario_(scenario),
      model_(VehicleModel::from_config(scenario.vehicle)),
      controller_(scenario.controller, model_),
      feedback_observer_(scenario.controller.feedback == Feedback::observer) {
  for (std::size_t i = 0; i < kChannels; ++i) {
    observer_gains_[i] = {scenario.observer.lambda[i], scenario.observer.alpha[i],
                          1.0 / scenario.observer.filter_tau};
  }
}

AugmentedState ClosedLoop::initial_state() const {
  AugmentedState x = AugmentedState::Zero();
  for (std::size_t i = 0; i < kPlantStates; ++i) x[AugmentedLayout::plant + i] = scenario_.initial_state[i];
  // q_hat(0) = q(0) or 0; v_hat(0) = 0; d_hat(0) = 0 (SPEC §3).
  if (scenario_.observer.initial == ObserverInitial::measured) {
    for (std::size_t i = 0; i < kChannels; ++i) {
      x[AugmentedLayout::position_estimate + i] = scenario_.initial_state[position_index(i)];
    }
  }
  return x;
}

ControlFailure ClosedLoop::derivative(const Exogenous& exo, const AugmentedState& x,
                                      AugmentedState& dx, LoopOutputs& outputs) const {
  using L = AugmentedLayout;
  PerChannel q, v, q_hat, v_hat, d_hat;
  for (std::size_t i = 0; i < kChannels; ++i) {
    q[i] = x[L::plant + position_index(i)];
    v[i] = x[L::plant + velocity_index(i)];
    q_hat[i] = x[L::position_estimate + i];
    v_hat[i] = x[L::velocity_estimate + i];
    d_hat[i] = x[L::disturbance_estimate + i];
  }
  outputs.cos_phi_cos_theta = std::cos(q[0]) * std::cos(q[1]);

  // Control from measured q and the fed-back velocity (SPEC §5).
  const PerChannel& v_bar = feedback_observer_ ? v_hat : v;
  const ControlFailure failure = controller_.compute(q, v_bar, d_hat, exo, outputs.cos_phi_cos_theta,
                                                     outputs.control, outputs.sliding_surface);
  if (failure != ControlFailure::none) return failure;

  // Plant (SPEC §2): dq = v, dv = f(q, v, u) + d.
  const PerChannel f_true = model_.nominal_acceleration(v, outputs.control, outputs.cos_phi_cos_theta);
  // Observer model f(q, v_hat, u) (SPEC §3).
  const PerChannel f_observer =
      model_.nominal_acceleration(v_hat, outputs.control, outputs.cos_phi_cos_theta);
  for (std::size_t i = 0; i < kChannels; ++i) {
    dx[L::plant + position_index(i)] = v[i];
    dx[L::plant + velocity_index(i)] = f_true[i] + exo.disturbance[i];
    const ObserverRates rates =
        super_twisting_rates(observer_gains_[i], q[i], q_hat[i], v_hat[i], d_hat[i], f_observer[i]);
    dx[L::position_estimate + i] = rates.position_estimate;
    dx[L::velocity_estimate + i] = rates.velocity_estimate;
    dx[L::disturbance_estimate + i] = rates.disturbance_estimate;
  }
  return ControlFailure::none;
}

}  // namespace quadsim
