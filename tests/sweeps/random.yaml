# A grid combined with Monte Carlo samples: 2 grid points x 3 samples.
base: ../../configs/case2.yaml
set: {simulation.duration: 0.2}
grid:
  controller.compensation: [true, false]
random:
  samples: 3
  seed: 42
  params:
    observer.filter_tau: {loguniform: [0.01, 0.1]}
    controller.k2: {uniform: [0.5, 2.0]}
