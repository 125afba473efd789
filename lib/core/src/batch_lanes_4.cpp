// The batch loop for 4 lanes (batch_lanes.inc).
#define QUADSIM_LANES 4
#define QUADSIM_KERNEL run_lanes_4
#include "batch_lanes.inc"
