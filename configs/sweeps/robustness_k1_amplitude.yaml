# The paper's central claim as a map: with the super-twisting observer's
# estimate fed back (compensation: true), tracking holds even when the switching
# gain k1 is below the disturbance amplitude; without it, the sliding mode only
# rejects disturbances that k1 dominates (k1 > amplitude).
#
# Base: case 2 (1.3 sin(0.5 t) on every channel through `disturbance.all`), so
# that one key sets the amplitude on all six channels. case3.yaml names each
# channel separately, where `disturbance.all` would change nothing.
#
#   build/quadsim sweep configs/sweeps/robustness_k1_amplitude.yaml --metrics-only
#
# 6 x 6 x 2 = 72 runs of 15 s; README "Parameter sweeps" shows how to read it.
base: ../case2.yaml
grid:
  controller.k1: [0.25, 0.5, 1.0, 1.5, 2.0, 3.0]
  disturbance.all.sines.0.amplitude: {linspace: [0.5, 3.0, 6]}   # 0.5, 1.0, ..., 3.0
  controller.compensation: [true, false]
