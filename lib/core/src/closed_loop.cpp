// The closed loop of single runs: ClosedLoopOf<double> for every layout.
#include "closed_loop_impl.hpp"

namespace quadsim {

template ClosedLoopOf<double>::ClosedLoopOf(const Scenario&);

#define QUADSIM_INSTANTIATE_LOOP(...)                                                             \
  template StateOf<__VA_ARGS__> ClosedLoopOf<double>::initial_state<__VA_ARGS__>(                           \
      const Exogenous&, const SensorModel&) const;                                                \
  template ControlFailure ClosedLoopOf<double>::derivative<__VA_ARGS__>(                                    \
      const Exogenous&, const SensorModel&, const StateOf<__VA_ARGS__>&,                          \
      StateOf<__VA_ARGS__>&, LoopOutputs&, const YawRotation*) const;                             \
  template ControlFailure ClosedLoopOf<double>::sample<__VA_ARGS__>(                                        \
      const Exogenous&, const SensorModel&, StateOf<__VA_ARGS__>&, HeldSample&,                   \
      const YawRotation*) const;                                                                  \
  template void ClosedLoopOf<double>::held_derivative<__VA_ARGS__>(                                         \
      const Exogenous&, const LoopOutputs&, const StateOf<__VA_ARGS__>&,                          \
      StateOf<__VA_ARGS__>&) const;                                                               \
  template PlantView ClosedLoopOf<double>::plant_view<__VA_ARGS__>(                                         \
      const Exogenous&, const StateOf<__VA_ARGS__>&, const LoopOutputs&, bool) const;

QUADSIM_INSTANTIATE_LOOP(AugmentedLayout)
QUADSIM_INSTANTIATE_LOOP(MeasuredLayout)
QUADSIM_INSTANTIATE_LOOP(LayoutOf<false, false>)
QUADSIM_INSTANTIATE_LOOP(LayoutOf<true, false>)
QUADSIM_INSTANTIATE_LOOP(LayoutOf<false, true>)
QUADSIM_INSTANTIATE_LOOP(LayoutOf<true, true>)
#undef QUADSIM_INSTANTIATE_LOOP

}  // namespace quadsim
