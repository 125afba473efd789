// The batch loop for 8 lanes (batch_lanes.inc).
#define QUADSIM_LANES 8
#define QUADSIM_KERNEL run_lanes_8
#include "batch_lanes.inc"
