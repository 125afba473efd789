// The closed loop as one ODE on the augmented state (SPEC §6): the plant, the
// observer and the controller composed, with the pieces SPEC §12.3 and §13 add
// (sensor, command filter, rotors, the controller's own model, the ESO). A
// continuous controller is evaluated inside the right-hand side at every stage; a
// sampled one (SPEC §13.3) at the samples, its input held in between.
#pragma once

#include <Eigen/Core>

#include <array>
#include <bit>
#include <cstdint>
#include <type_traits>

#include "quadsim/core/actuators.hpp"
#include "quadsim/core/command_filter.hpp"
#include "quadsim/core/controller.hpp"
#include "quadsim/core/integrator.hpp"
#include "quadsim/core/model.hpp"
#include "quadsim/core/observer.hpp"
#include "quadsim/core/scenario.hpp"
#include "quadsim/core/sensor.hpp"
#include "quadsim/core/simd.hpp"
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
/// The augmented state of a batch: the state of lane k in lane k of every
/// component, with the element-wise operations the integrators use in the order
/// Eigen evaluates them for a single run, so that every lane gets its bits.
template <class T, std::size_t N>
struct LaneState {
  std::array<T, N> values;

  static LaneState Zero() { return LaneState{}; }
  void setZero() { values = {}; }
  T& operator[](std::size_t i) { return values[i]; }
  const T& operator[](std::size_t i) const { return values[i]; }
  T* data() { return values.data(); }
  const T* data() const { return values.data(); }

  // The integrators' element-wise operations (integrator.hpp), each in one pass,
  // unrolled: N is fixed, and the loop's counter and branch were a third of its
  // instructions.
  friend void add_scaled(LaneState& out, const LaneState& x, double h, const LaneState& k) {
#pragma GCC unroll 64
    for (std::size_t i = 0; i < N; ++i) out.values[i] = x.values[i] + h * k.values[i];
  }
  friend void add_rk4_increment(LaneState& out, const LaneState& x, double h6, const LaneState& k1,
                                const LaneState& k2, const LaneState& k3, const LaneState& k4) {
#pragma GCC unroll 64
    for (std::size_t i = 0; i < N; ++i) out.values[i] = rk4_component(x, h6, k1, k2, k3, k4, i);
  }
};

/// A single run's state is an Eigen vector; a batch's, lanes of doubles.
template <class Layout, class T = double>
using StateOf = std::conditional_t<simd::kScalar<T>,
                                   Eigen::Matrix<double, static_cast<int>(Layout::size), 1>,
                                   LaneState<T, Layout::size>>;
using AugmentedState = StateOf<AugmentedLayout>;

/// The augmented state's channel blocks, read once per evaluation.
template <class T>
struct ChannelBlocksOf {
  PerChannelOf<T> q, v, q_hat, v_hat, d_hat;
};

/// What one evaluation of the law computed besides the derivative, in every lane
/// of a batch.
template <class T>
struct LoopOutputsOf {
  InputsOf<T> control{};              // commanded u_c (attitude mode: the desired ux, uy)
  PerChannelOf<T> sliding_surface{};  // s_i
  // Of the measured attitude: the law's and §5.3's cos(phi) cos(theta), and in
  // attitude mode the thrust direction of the observer's f_x, f_y.
  AttitudeTermsOf<T> attitude{};
  // Of the true attitude q, the plant's (continuous control; not on the paper's path).
  AttitudeTermsOf<T> true_attitude{};
  PerChannelOf<T> measurement{};  // y; written only with a sensor (else y = q)
  TiltReferencesOf<T> tilt{};       // attitude mode: the phi, theta references the law used
  TiltCommandOf<T> tilt_command{};  // attitude mode: phi_c, theta_c
  RotorCommandOf<T> rotor_command{};  // rotors: omega_c and f_c / k_f before the clamp
};
using LoopOutputs = LoopOutputsOf<double>;
using ChannelBlocks = ChannelBlocksOf<double>;

/// The observer values q_hat, v_hat, d_hat of every channel.
template <class T>
struct ObserverEstimatesOf {
  PerChannelOf<T> position{}, velocity{}, disturbance{};
};
using ObserverEstimates = ObserverEstimatesOf<double>;

/// What a sampled controller holds from sample j to j+1 (SPEC §13.3): the law's
/// outputs at t_j and the observer values that computed them, in every lane of a
/// batch.
template <class T>
struct HeldSampleOf {
  LoopOutputsOf<T> outputs;
  ObserverEstimatesOf<T> estimates;
};
using HeldSample = HeldSampleOf<double>;

/// What the plant gets and what the records need of the true state at t_k.
template <class T>
struct PlantViewOf {
  MixedInputsOf<T> applied{};  // U1..U4 the plant gets
  RotorValuesOf<T> rotor_speed{};
  PerChannelOf<T> lumped_disturbance{};  // delta (SPEC §13.7)
};
using PlantView = PlantViewOf<double>;

/// T is double (one scenario) or a lane type (simd.hpp) whose lane k is
/// scenario k's, the scenarios of one batch_key (batch.cpp).
template <class T>
class ClosedLoopOf {
 public:
  using Sensor = SensorOf<T>;
  using Outputs = LoopOutputsOf<T>;
  using Exo = ExogenousOf<T>;

  explicit ClosedLoopOf(const Scenario& scenario)
    requires simd::kScalar<T>;
  /// The lanes of single-run loops of(0), of(1), ... of one batch_key.
  template <class Of>
  static ClosedLoopOf gather(Of&& of);

  /// x(0) (SPEC §3, §13.1, §13.2): the plant's initial state, q_hat(0) = y_0 or 0,
  /// a_f(0) = a_c(0) and omega(0) = omega_c(0) from the law at t = 0.
  template <class Layout>
  [[nodiscard]] StateOf<Layout, T> initial_state(const Exo& exo,
                                              const Sensor& sensor) const;

  /// Continuous control: dx = F(x, exo) with the law inside. x may be a stage's
  /// state unevaluated (StageStateOf, integrator.hpp). `exo` may also be one
  /// set of signals for every lane (PackedSignals). `yaw`: a batch in attitude
  /// mode, psi_d's rotation at exo's time (yaw_rotation of exo.reference[2]),
  /// which its loop takes once per stage time; a single run takes it with the
  /// attitude's sines, and passes none.
  template <class Layout, class State = StateOf<Layout, T>, class ExoIn = Exo>
  FailureOf<T> derivative(const ExoIn& exo, const Sensor& sensor, const State& x,
                          StateOf<Layout, T>& dx, Outputs& outputs,
                          const YawRotationOf<T>* yaw = nullptr) const;

  /// Sampled control at t_j: measures, computes u_j into `held`, and steps the
  /// observer (forward Euler) and the command filter (exact ZOH) in x over Ts.
  /// `yaw` as for derivative(). A call, as GCC 12 made it before `yaw`: inlined
  /// into the loop, it cost a continuous single run with rotors 2 % more
  /// instructions (callgrind), where it never runs.
  template <class Layout>
  [[gnu::noinline]] FailureOf<T> sample(const Exo& exo, const Sensor& sensor,
                                        StateOf<Layout, T>& x, HeldSampleOf<T>& held,
                                        const YawRotationOf<T>* yaw = nullptr) const;

  /// Sampled control between samples: the plant and rotor lag under the held input;
  /// the observer and filter states have zero derivative.
  template <class Layout>
  void held_derivative(const Exo& exo, const Outputs& held, const StateOf<Layout, T>& x,
                       StateOf<Layout, T>& dx) const;

  /// Applied inputs, rotor speeds and the lumped disturbance at the state x of
  /// t_k, with the commanded inputs `law` computed there (`law_at_x`: derivative()
  /// at x itself, whose true attitude terms are x's) or held.
  template <class Layout>
  [[nodiscard]] PlantViewOf<T> plant_view(const Exo& exo, const StateOf<Layout, T>& x,
                                          const Outputs& law, bool law_at_x) const;

  /// A batch's lane 0.
  [[nodiscard]] const Scenario& scenario() const {
    if constexpr (simd::kScalar<T>) {
      return scenario_;
    } else {
      return *scenario_;
    }
  }
  [[nodiscard]] const RotorSetOf<T>& rotors() const { return rotors_; }
  /// Ts / dt, 0 for a continuous controller.
  [[nodiscard]] long long sample_steps() const { return sample_steps_; }

 private:
  // The helpers of the right-hand side are forced inline: as calls they cost the
  // paper's loop a third of its speed (callgrind, case 3).
  /// A right-hand side's switching law: fixed at compile time (FixedLaw, a
  /// batch's paper loop with the sign law, whose blocks then stay out of
  /// memory), or the controller's, chosen inside the law (SwitchingAtRunTime).
  /// kPapersMethod: besides, every lane feeds back v_hat and compensates with
  /// d_hat (the paper's method, case 3), so that v_bar is v_hat, w d_hat is
  /// d_hat, and the observer's model takes the law's coupling terms of v_hat:
  /// the same products of the same values where the controller's model
  /// coefficients are the observer model's (papers_method_).
  struct SwitchingAtRunTime {
    static constexpr bool papers_method = false;
  };
  template <Switching kKind, bool kPapersMethod = false>
  struct FixedLaw {
    static constexpr Switching value = kKind;
    static constexpr bool papers_method = kPapersMethod;
  };
  template <class Layout, class Kind, class State, class ExoIn>
  [[gnu::always_inline]] FailureOf<T> derivative_as(const ExoIn& exo, const Sensor& sensor,
                                                    const State& x, StateOf<Layout, T>& dx,
                                                    Outputs& outputs,
                                                    const YawRotationOf<T>* yaw) const;
  /// `coupling`: Kind::papers_method's law coupling terms (compute_with).
  template <class Layout, class Kind, class State, class ExoIn>
  [[gnu::always_inline]] FailureOf<T> evaluate_law(const ExoIn& exo, const Sensor& sensor,
                                                   const ChannelBlocksOf<T>& blocks,
                                                   const State& x, Outputs& outputs,
                                                   const YawRotationOf<T>* yaw,
                                                   CouplingTermsOf<T>* coupling = nullptr) const;
  template <class Kind, class Tilt, class ExoIn>
  [[gnu::always_inline]] FailureOf<T> compute_law(const PerChannelOf<T>& y,
                                                  const PerChannelOf<T>& v_bar,
                                                  const PerChannelOf<T>& d_hat, const ExoIn& exo,
                                                  Outputs& outputs, Tilt&& tilt,
                                                  CouplingTermsOf<T>* coupling) const;
  /// omega_c from the law's U1..U4, with rotors (SPEC §13.2).
  template <class Layout>
  [[gnu::always_inline]] void command_rotors(Outputs& outputs) const;
  template <class Layout, class State>
  [[nodiscard, gnu::always_inline]] MixedInputsOf<T> applied_inputs(const State& x,
                                                                    const Outputs& law) const;
  template <class Layout, class State>
  [[nodiscard]] RotorValuesOf<T> rotor_speeds(const State& x, const Outputs& law) const;
  /// f(q, v, U) of the plant (SPEC §2, §13.1): applied U1..U4 and the law's ux, uy
  /// (or the thrust direction of the true angles in attitude mode), with the
  /// attitude terms of the true q.
  template <class Layout>
  [[nodiscard, gnu::always_inline]] PerChannelOf<T> plant_acceleration(
      const PerChannelOf<T>& v, const AttitudeTermsOf<T>& attitude, const MixedInputsOf<T>& applied,
      const InputsOf<T>& law) const;
  /// f_hat(q, v, u_c) of the controller's model (SPEC §3, §13.1, §13.4), with the
  /// attitude terms of q.
  template <class Layout>
  [[nodiscard, gnu::always_inline]] PerChannelOf<T> model_acceleration(
      const PerChannelOf<T>& v, const InputsOf<T>& u, const AttitudeTermsOf<T>& attitude) const;

  // The pieces a layout composes: fixed by it where it can be, else chosen at run time.
  template <class Layout>
  [[nodiscard]] static bool sensor_on(const Sensor& sensor) {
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
  [[nodiscard]] const VehicleModelOf<T>& observer_model() const {
    if constexpr (Layout::paper_pieces) {
      return plant_model_;
    } else {
      return control_model_;
    }
  }

  template <class>
  friend class ClosedLoopOf;
  ClosedLoopOf(const ClosedLoopOf<double>& first, SlidingModeControllerOf<T> controller)
      : scenario_(&first.scenario_),
        controller_(std::move(controller)),
        feedback_observer_(first.feedback_observer_),
        eso_(first.eso_),
        rotors_on_(first.rotors_on_),
        sample_steps_(first.sample_steps_),
        sample_time_(first.sample_time_) {}

  // A batch's lane 0's, which the batch outlives.
  std::conditional_t<simd::kScalar<T>, Scenario, const Scenario*> scenario_;
  VehicleModelOf<T> plant_model_;    // the vehicle
  VehicleModelOf<T> control_model_;  // controller.model (SPEC §13.4)
  SlidingModeControllerOf<T> controller_;
  std::array<ObserverGainsOf<T>, kChannels> observer_gains_{};
  std::array<EsoGainsOf<T>, kChannels> eso_gains_{};
  CommandFilterOf<T> command_filter_;
  T max_tilt_;  // attitude mode (SPEC §5.4)
  RotorSetOf<T> rotors_;
  bool feedback_observer_;
  // A batch whose every lane feeds back v_hat, compensates (w = 1) and has the
  // observer model's coupling coefficients bit for bit in its controller model
  // (the paper's pieces: both are the vehicle's): FixedLaw's kPapersMethod.
  bool papers_method_ = false;
  bool eso_;
  bool rotors_on_;
  long long sample_steps_;
  double sample_time_;  // Ts, the same in every lane (batch_key)
  T step_over_tau_{};   // Ts / tau of the sampled STO
};
using ClosedLoop = ClosedLoopOf<double>;

template <class T>
template <class Of>
ClosedLoopOf<T> ClosedLoopOf<T>::gather(Of&& of) {
  ClosedLoopOf out(of(0), SlidingModeControllerOf<T>::gather([&](std::size_t k) -> const auto& {
                     return of(k).controller_;
                   }));
  out.command_filter_ = CommandFilterOf<T>::gather(
      [&](std::size_t k) -> const CommandFilter& { return of(k).command_filter_; });
  out.max_tilt_ = simd::gather<T>([&](std::size_t k) { return of(k).max_tilt_; });
  out.step_over_tau_ = simd::gather<T>([&](std::size_t k) { return of(k).step_over_tau_; });
  out.rotors_ = RotorSetOf<T>::gather([&](std::size_t k) -> const RotorSet& {
    return of(k).rotors_;
  });
  out.plant_model_ = VehicleModelOf<T>::gather([&](std::size_t k) -> const VehicleModel& {
    return of(k).plant_model_;
  });
  const auto bits = [](const std::array<double, 3>& coupling) {
    return std::bit_cast<std::array<std::uint64_t, 3>>(coupling);
  };
  out.papers_method_ = out.feedback_observer_ && out.controller_.compensates_everywhere();
  for (std::size_t k = 0; k < simd::kLaneCount<T>; ++k) {
    const ClosedLoopOf<double>& one = of(k);
    out.papers_method_ = out.papers_method_ && bits(one.plant_model_.coupling) ==
                                                   bits(one.controller_.model().coupling);
  }
  out.control_model_ = VehicleModelOf<T>::gather([&](std::size_t k) -> const VehicleModel& {
    return of(k).control_model_;
  });
  for (std::size_t i = 0; i < kChannels; ++i) {
    const auto lanes = [&](auto member) {
      return simd::gather<T>([&](std::size_t k) { return member(of(k).observer_gains_[i]); });
    };
    out.observer_gains_[i] = {lanes([](const ObserverGains& g) { return g.lambda; }),
                              lanes([](const ObserverGains& g) { return g.alpha; }),
                              lanes([](const ObserverGains& g) { return g.inverse_tau; })};
    const auto eso_lanes = [&](auto member) {
      return simd::gather<T>([&](std::size_t k) { return member(of(k).eso_gains_[i]); });
    };
    out.eso_gains_[i] = {eso_lanes([](const EsoGains& g) { return g.three_omega; }),
                         eso_lanes([](const EsoGains& g) { return g.three_omega_sq; }),
                         eso_lanes([](const EsoGains& g) { return g.omega_cubed; })};
  }
  return out;
}

}  // namespace quadsim
