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
  using T = simd::Lanes<QUADSIM_LANES>;
  if (run_support::rotor_lag(scenarios[0])) {
    lockstep::run_lanes<LayoutOf<false, true>, T>(scenarios, count, options, recorders, results);
  } else if (!run_support::paper_pieces(scenarios[0])) {
    lockstep::run_lanes<LayoutOf<false, false>, T>(scenarios, count, options, recorders, results);
  } else if (scenarios[0].sensors.active()) {
    lockstep::run_lanes<MeasuredLayout, T>(scenarios, count, options, recorders, results);
  } else {
    lockstep::run_lanes<AugmentedLayout, T>(scenarios, count, options, recorders, results);
  }
}

}  // namespace quadsim::batch_kernels
