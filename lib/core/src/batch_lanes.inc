// One instruction set's batch loop: included by batch_lanes_N.cpp with
// QUADSIM_LANES and QUADSIM_KERNEL set, built with that set's flags (lib/CMakeLists.txt).
// Nothing here but the lockstep loop over Lanes<N>: the single-run code it needs
// is called out of line (run_support.hpp), so that no copy of it is built for
// this instruction set.
#include "batch_kernels.hpp"
#include "lockstep.hpp"

namespace quadsim::batch_kernels {

void QUADSIM_KERNEL(const Scenario* scenarios, std::size_t count, const RunOptions& options,
                    Recorder* const* recorders, RunResult* results) {
  lockstep::run_on_its_layout<simd::Lanes<QUADSIM_LANES>>(scenarios, count, options, recorders,
                                                           results);
}

}  // namespace quadsim::batch_kernels
