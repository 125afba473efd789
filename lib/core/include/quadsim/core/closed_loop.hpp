// The closed loop as one ODE on the augmented state (SPEC §6): the plant, the
// observer and the controller composed, with the pieces SPEC §12.3 and §13 add
// (sensor, command filter, rotors, the controller's own model, the ESO). A
// continuous controller is evaluated inside the right-hand side at every stage; a
// sampled one (SPEC §13.3) at the samples, its input held in between.
#pragma once

#include <Eigen/Core>

#include "quadsim/core/actuators.hpp"
#include "quadsim/core/command_filter.hpp"
#include "quadsim/core/controller.hpp"
#include "quadsim/core/model.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/sensor.hpp"
#include "quadsim/core/types.hpp"

namespace quadsim {

/// Augmented state layout (docs/design.md): plant (12, SPEC §1) | q_hat (6) |
/// v_hat (6) | d_hat (6) | command filter phi_f, dphi_f, theta_f, dtheta_f (4, in
/// attitude mode) | rotor speeds w1..w4 (4, rotors with a lag). The blocks a
/// scenario does not use are not there: the paper's loop keeps its 30 states.
/// kPaperPieces: the STO, ideal actuators, the vehicle's own model, a continuous
/// controller and a sensor only if kSensor, known when the scenario is built, so
/// that the paper's right-hand side and loop carry no branch on those pieces;
/// without it they are chosen at run time.
template <bool kCommandFilter, bool kRotorLag, bool kPaperPieces = false, bool kSensor = false>
struct LayoutOf {
  static_assert(!kPaperPieces || (!kCommandFilter && !kRotorLag));
  static_assert(!kSensor || kPaperPieces);
  static constexpr bool has_command_filter = kCommandFilter;
  static constexpr bool has_rotor_lag = kRotorLag;
  static constexpr bool paper_pieces = kPaperPieces;
  static constexpr bool has_sensor = kSensor;
  static constexpr std::size_t plant = 0;
  static constexpr std::size_t position_estimate = kPlantStates;
  static constexpr std::size_t velocity_estimate = position_estimate + kChannels;
  static constexpr std::size_t disturbance_estimate = velocity_estimate + kChannels;
  static constexpr std::size_t command_filter = disturbance_estimate + kChannels;
  static constexpr std::size_t rotor_speed = command_filter + (kCommandFilter ? 4 : 0);
  static constexpr std::size_t size = rotor_speed + (kRotorLag ? kRotors : 0);
};
/// The paper's loop: plant, q_hat, v_hat, d_hat (30 states), its pieces only.
using AugmentedLayout = LayoutOf<false, false, true>;
/// The paper's loop measured by a sensor (SPEC §12.3).
using MeasuredLayout = LayoutOf<false, false, true, true>;
template <class Layout>
using StateOf = Eigen::Matrix<double, static_cast<int>(Layout::size), 1>;
using AugmentedState = StateOf<AugmentedLayout>;

/// The augmented state's channel blocks, read once per evaluation.
struct ChannelBlocks {
  PerChannel q, v, q_hat, v_hat, d_hat;
};

/// What one evaluation of the law computed besides the derivative.
struct LoopOutputs {
  Inputs control{};               // commanded u_c (attitude mode: the desired ux, uy)
  PerChannel sliding_surface{};   // s_i
  // Of the measured attitude: the law's and §5.3's cos(phi) cos(theta), and in
  // attitude mode the thrust direction of the observer's f_x, f_y.
  AttitudeTerms attitude{};
  // Of the true attitude q, the plant's (continuous control; not on the paper's path).
  AttitudeTerms true_attitude{};
  PerChannel measurement{};       // y; written only with a sensor (else y = q)
  TiltReferences tilt{};          // attitude mode: the phi, theta references the law used
  TiltCommand tilt_command{};     // attitude mode: phi_c, theta_c
  RotorCommand rotor_command{};   // rotors: omega_c and f_c / k_f before the clamp
};

/// What a sampled controller holds from sample j to j+1 (SPEC §13.3): the law's
/// outputs at t_j and the observer values that computed them.
struct HeldSample {
  LoopOutputs outputs;
  PerChannel position_estimate{}, velocity_estimate{}, disturbance_estimate{};
};

/// What the plant gets and what the records need of the true state at t_k.
struct PlantView {
  MixedInputs applied{};  // U1..U4 the plant gets
  RotorValues rotor_speed{};
  PerChannel lumped_disturbance{};  // delta (SPEC §13.7)
};

class ClosedLoop {
 public:
  explicit ClosedLoop(const Scenario& scenario);

  /// x(0) (SPEC §3, §13.1, §13.2): the plant's initial state, q_hat(0) = y_0 or 0,
  /// a_f(0) = a_c(0) and omega(0) = omega_c(0) from the law at t = 0.
  template <class Layout>
  [[nodiscard]] StateOf<Layout> initial_state(const Exogenous& exo,
                                              const SensorModel& sensor) const;

  /// Continuous control: dx = F(x, exo) with the law inside.
  template <class Layout>
  ControlFailure derivative(const Exogenous& exo, const SensorModel& sensor,
                            const StateOf<Layout>& x, StateOf<Layout>& dx,
                            LoopOutputs& outputs) const;

  /// Sampled control at t_j: measures, computes u_j into `held`, and steps the
  /// observer (forward Euler) and the command filter (exact ZOH) in x over Ts.
  template <class Layout>
  ControlFailure sample(const Exogenous& exo, const SensorModel& sensor, StateOf<Layout>& x,
                        HeldSample& held) const;

  /// Sampled control between samples: the plant and rotor lag under the held input;
  /// the observer and filter states have zero derivative.
  template <class Layout>
  void held_derivative(const Exogenous& exo, const LoopOutputs& held, const StateOf<Layout>& x,
                       StateOf<Layout>& dx) const;

  /// Applied inputs, rotor speeds and the lumped disturbance at the state x of
  /// t_k, with the commanded inputs `law` computed there (`law_at_x`: derivative()
  /// at x itself, whose true attitude terms are x's) or held.
  template <class Layout>
  [[nodiscard]] PlantView plant_view(const Exogenous& exo, const StateOf<Layout>& x,
                                     const LoopOutputs& law, bool law_at_x) const;

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const RotorSet& rotors() const { return rotors_; }
  /// Ts / dt, 0 for a continuous controller.
  [[nodiscard]] long long sample_steps() const { return sample_steps_; }

 private:
  // The helpers of the right-hand side are forced inline: as calls they cost the
  // paper's loop a third of its speed (callgrind, case 3).
  template <class Layout>
  [[gnu::always_inline]] ControlFailure evaluate_law(const Exogenous& exo,
                                                     const SensorModel& sensor,
                                                     const ChannelBlocks& blocks,
                                                     const StateOf<Layout>& x,
                                                     LoopOutputs& outputs) const;
  /// omega_c from the law's U1..U4, with rotors (SPEC §13.2).
  template <class Layout>
  [[gnu::always_inline]] void command_rotors(LoopOutputs& outputs) const;
  template <class Layout>
  [[nodiscard, gnu::always_inline]] MixedInputs applied_inputs(const StateOf<Layout>& x,
                                                              const LoopOutputs& law) const;
  template <class Layout>
  [[nodiscard]] RotorValues rotor_speeds(const StateOf<Layout>& x, const LoopOutputs& law) const;
  /// f(q, v, U) of the plant (SPEC §2, §13.1): applied U1..U4 and the law's ux, uy
  /// (or the thrust direction of the true angles in attitude mode), with the
  /// attitude terms of the true q.
  template <class Layout>
  [[nodiscard, gnu::always_inline]] PerChannel plant_acceleration(
      const PerChannel& v, const AttitudeTerms& attitude, const MixedInputs& applied,
      const Inputs& law) const;
  /// f_hat(q, v, u_c) of the controller's model (SPEC §3, §13.1, §13.4), with the
  /// attitude terms of q.
  template <class Layout>
  [[nodiscard, gnu::always_inline]] PerChannel model_acceleration(
      const PerChannel& v, const Inputs& u, const AttitudeTerms& attitude) const;

  // The pieces a layout composes: fixed by it where it can be, else chosen at run time.
  template <class Layout>
  [[nodiscard]] static bool sensor_on(const SensorModel& sensor) {
    if constexpr (Layout::paper_pieces) {
      return Layout::has_sensor;
    } else {
      return sensor.active();
    }
  }
  template <class Layout>
  [[nodiscard]] bool rotors_on() const {
    if constexpr (Layout::has_rotor_lag || Layout::paper_pieces) {
      return Layout::has_rotor_lag;
    } else {
      return rotors_on_;
    }
  }
  template <class Layout>
  [[nodiscard]] bool eso_on() const {
    if constexpr (Layout::paper_pieces) {
      return false;
    } else {
      return eso_;
    }
  }
  /// The observer's model: the vehicle's own on the paper's path (the controller's
  /// is then equal to it bit for bit), where one object lets f and f_hat share
  /// their input terms.
  template <class Layout>
  [[nodiscard]] const VehicleModel& observer_model() const {
    if constexpr (Layout::paper_pieces) {
      return plant_model_;
    } else {
      return control_model_;
    }
  }

  Scenario scenario_;
  VehicleModel plant_model_;    // the vehicle
  VehicleModel control_model_;  // controller.model (SPEC §13.4)
  SlidingModeController controller_;
  std::array<ObserverGains, kChannels> observer_gains_{};
  std::array<EsoGains, kChannels> eso_gains_{};
  CommandFilter command_filter_;
  RotorSet rotors_;
  bool feedback_observer_;
  bool eso_;
  bool rotors_on_;
  long long sample_steps_;
  double sample_time_;
  double step_over_tau_;  // Ts / tau of the sampled STO
};

}  // namespace quadsim
