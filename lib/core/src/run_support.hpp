// What the lockstep loop (lockstep.hpp) asks of single-run code: messages, x(0),
// the records. Defined once in simulation.cpp, which is built for the baseline
// instruction set: a batch kernel built for AVX2 or AVX-512F calls these rather
// than compiling its own copies of fmt, Eigen or the recorder's code, copies the
// linker could pick for every caller (docs/design.md, "Batches").
#pragma once

#include <string>

#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/simulation.hpp"

namespace quadsim {
class ExogenousSource;
}

namespace quadsim::run_support {

/// One scenario's single-run pieces: its loop, signals and sensor.
struct LanePieces;
[[nodiscard]] LanePieces* make_lane_pieces(const Scenario& scenario);
void destroy(LanePieces* pieces);
[[nodiscard]] const ClosedLoop& loop_of(const LanePieces& pieces);
[[nodiscard]] ExogenousSource& signals_of(LanePieces& pieces);
[[nodiscard]] SensorModel& sensor_of(LanePieces& pieces);

/// Whether the scenario has the pieces LayoutOf's kPaperPieces fixes: the STO,
/// the vehicle's own model, ideal actuators, continuous control, no attitude mode.
[[nodiscard]] bool paper_pieces(const Scenario& scenario);
/// Whether the scenario's rotors lag (SPEC §13.2): the layout with their speeds.
[[nodiscard]] bool rotor_lag(const Scenario& scenario);
/// Whether the scenario runs in attitude mode (SPEC §13.1): the layout with the
/// command filter.
[[nodiscard]] bool command_filter(const Scenario& scenario);

/// "interrupted at t = ... s (step k)".
std::string interrupted(double t, long long k);
/// The failure of the law at t_k; `law` holds what the failed evaluation computed.
std::string diverged_in_law(double t, long long k, ControlFailure failure, const LoopOutputs& law);
/// The failure of the law at a stage of the RK4 step from t_k.
std::string diverged_in_step(double t, long long k, ControlFailure failure,
                             const LoopOutputs& stage);
/// A state that left the bounds of SPEC §5.3 at t_k.
std::string diverged_state(double t, long long k, const std::string& problem);

/// Empty when the state x (Layout::size values) is sane; otherwise what is wrong
/// with it (SPEC §5.3).
template <class Layout>
std::string state_problem(const double* x);

/// x(0) of a single run into x (Layout::size values); the sensor holds n_0.
template <class Layout>
void initial_state(const ClosedLoop& loop, const Exogenous& exo, const SensorModel& sensor,
                   double* x);

/// Records sample k from the state x at t_k, what the law computed there (or, with
/// a sampled controller, holds) and the plant's view (applied inputs, rotor
/// speeds, delta). The observer values are x's, or the `held` ones that computed
/// a sampled controller's input (SPEC §13.3).
template <class Layout>
void record(Recorder& recorder, long long k, double t, const double* x, const Exogenous& exo,
            const LoopOutputs& law, const PlantView& view, const ObserverEstimates* held);

/// On divergence of continuous control: records the last good sample k (state x
/// at t_k) again from the scenario's signals and the law at x.
template <class Layout>
void record_replayed(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                     const SensorModel& sensor, const double* x, long long k, double t);

/// On divergence of sampled control: records the last good sample k (state x at
/// t_k) again from the scenario's signals and what the controller held at t_k.
template <class Layout>
void record_held(Recorder& recorder, const Scenario& scenario, const ClosedLoop& loop,
                 const double* x, long long k, double t, const HeldSample& held);

}  // namespace quadsim::run_support
