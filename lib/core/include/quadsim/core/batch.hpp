// Batches: up to eight scenarios of one structure run in lockstep, one per lane
// of a vector register (docs/design.md, "Batches"). Lane k of a batch gives
// exactly what simulate() gives for scenario k, bit for bit: metrics, trajectory,
// status, divergence time and message.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simulation.hpp"

namespace quadsim {

/// The instruction sets a batch can run on, each with its lane count: one
/// double (the single run), SSE2 (2 lanes, every x86-64), AVX2 (4), AVX-512F (8).
enum class LanePath { scalar, sse2, avx2, avx512 };

[[nodiscard]] std::size_t lanes_of(LanePath path);
[[nodiscard]] std::string_view name_of(LanePath path);
/// The paths this CPU runs, narrowest first (scalar and sse2 always).
[[nodiscard]] std::vector<LanePath> available_lane_paths();
/// The widest path this CPU runs with at most `max_lanes` lanes (0: no limit).
[[nodiscard]] LanePath widest_lane_path(std::size_t max_lanes = 0);

/// Scenarios with the same key can share a batch: they differ only in numbers
/// (gains, amplitudes, tau, seeds, model and rotor parameters, signal terms). The
/// key names the structure: attitude mode, rotors and their lag, the observer
/// kind, a model mismatch, switching law, feedback, sample time, integrator, dt,
/// duration, sensor, trajectory settings, each spectrum term's component count.
[[nodiscard]] std::string batch_key(const Scenario& scenario);

/// Runs the scenarios (validated, all with one batch_key, at most
/// lanes_of(path) of them; std::invalid_argument otherwise) in lockstep on
/// `path`. results[k] equals simulate(scenarios[k], options, recorders[k]) bit for
/// bit. `recorders` is empty (no trajectories) or has one entry per scenario
/// (null: none for that lane). A lane that diverges stops there; the others go on.
[[nodiscard]] std::vector<RunResult> simulate_batch(std::span<const Scenario> scenarios,
                                                    const RunOptions& options,
                                                    std::span<Recorder* const> recorders,
                                                    LanePath path);

}  // namespace quadsim
