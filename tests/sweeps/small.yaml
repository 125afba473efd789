# 2 x 3 x 2 = 12 short runs of case 2: the sweep that the CLI tests and the
# Slurm test run (with -j 1 and -j 2, sharded, resumed, interrupted).
base: ../../configs/case2.yaml
set: {simulation.duration: 0.2}
grid:
  controller.k1: [0.5, 2.0]
  disturbance.all.sines.0.amplitude: {linspace: [0.5, 3.0, 3]}
zip:
  controller.k2: [1.0, 2.0]
  observer.alpha: [8.0, 12.0]
