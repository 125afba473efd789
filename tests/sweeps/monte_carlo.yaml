# Seeds and statistics: compensation x offset x 3 seeds = 12 short
# runs; the 50 rad/s^2 offset diverges (SPEC §5.3) with and without
# compensation, so those groups have no completed run and no pair. Paired
# along compensation, baseline true.
base: ../../configs/case2.yaml
set: {simulation.duration: 0.5}
grid:
  controller.compensation: [true, false]
  disturbance.all.offset: [0.5, 50.0]
seeds: 3
statistics: {paired: controller.compensation}
