// The batch loop built once per instruction set (batch_lanes.inc): each
// run_lanes_N runs 1 to N scenarios of one batch_key (batch.cpp checks that).
#pragma once

#include <cstddef>

#include "quadsim/core/scenario.hpp"
#include "quadsim/core/simulation.hpp"

namespace quadsim::batch_kernels {

using Kernel = void (*)(const Scenario* scenarios, std::size_t count, const RunOptions& options,
                        Recorder* const* recorders, RunResult* results);

void run_lanes_2(const Scenario*, std::size_t, const RunOptions&, Recorder* const*, RunResult*);
#if defined(QUADSIM_LANE_KERNELS_X86)
void run_lanes_4(const Scenario*, std::size_t, const RunOptions&, Recorder* const*, RunResult*);
void run_lanes_8(const Scenario*, std::size_t, const RunOptions&, Recorder* const*, RunResult*);
#endif

}  // namespace quadsim::batch_kernels
