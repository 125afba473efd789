// The closed loop as one ODE on the augmented state (SPEC §6): plant, observer
// and the continuous-time controller evaluated inside the right-hand side.
#pragma once

#include <Eigen/Core>

#include "quadsim/core/controller.hpp"
#include "quadsim/core/model.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

/// Augmented state layout: plant (12, SPEC §1) | q_hat (6) | v_hat (6) | d_hat (6).
struct AugmentedLayout {
  static constexpr std::size_t plant = 0;
  static constexpr std::size_t position_estimate = kPlantStates;
  static constexpr std::size_t velocity_estimate = position_estimate + kChannels;
  static constexpr std::size_t disturbance_estimate = velocity_estimate + kChannels;
  static constexpr std::size_t size = disturbance_estimate + kChannels;
};
using AugmentedState = Eigen::Matrix<double, AugmentedLayout::size, 1>;

/// What one right-hand-side evaluation computed besides the derivative.
struct LoopOutputs {
  Inputs control{};
  PerChannel sliding_surface{};
  double cos_phi_cos_theta = 1.0;
};

class ClosedLoop {
 public:
  explicit ClosedLoop(const Scenario& scenario);

  [[nodiscard]] AugmentedState initial_state() const;

  /// dx = F(x, exo); also the inputs and sliding variables it used.
  ControlFailure derivative(const Exogenous& exo, const AugmentedState& x,
                            AugmentedState& dx, LoopOutputs& outputs) const;

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }

 private:
  Scenario scenario_;
  VehicleModel model_;
  SlidingModeController controller_;
  std::array<ObserverGains, kChannels> observer_gains_{};
  bool feedback_observer_;
};

}  // namespace quadsim
