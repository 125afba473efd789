# Case 3's z-channel gains k1, k2 and lambda searched against the z tracking
# error (SPEC §14), from the paper's k1 = k2 = lambda = 1. The bounds keep k1
# below the observer's B = 8 and lambda, k2 within an order of magnitude of the
# paper's; log scale, since a gain's effect goes with its ratio.
#
#   build/quadsim tune configs/tune/case3_gains.yaml -j 2
#   build/quadsim run results/tune-case3_gains/best.yaml
base: ../case3.yaml
# Per-channel maps, so that the z entries can be searched alone (SPEC §10).
set: {controller.k1: {default: 1.0}, controller.k2: {default: 1.0}, controller.lambda: {default: 1.0}}
parameters:
  controller.k1.z: {bounds: [0.1, 5.0], scale: log}
  controller.k2.z: {bounds: [0.1, 10.0], scale: log}
  controller.lambda.z: {bounds: [0.1, 10.0], scale: log}
objective: tracking.z.ISE
algorithm: {name: cmaes, population: 16, generations: 30, seed: 1}
