// The batch loop for 2 lanes (batch_lanes.inc).
#define QUADSIM_LANES 2
#define QUADSIM_KERNEL run_lanes_2
#include "batch_lanes.inc"
