# The z gains of the paper's helix in Dryden turbulence (configs/beyond/
# dryden_helix.yaml), tuned for the mean z tracking error over 8 realisations
# of the turbulence (seeds 1..8, common random numbers: every candidate flies
# the same 8), with the collective thrust U1 never above 20 N. 5 s runs keep
# the budget (16 x 21 candidates x 8 seeds) to minutes on two cores.
#
#   build/quadsim tune configs/tune/turbulence_robust.yaml -j 2
#   build/quadsim sweep configs/tune/turbulence_robust_check.yaml --metrics-only -j 2
# The second command compares the tuned gains with the paper's on 20 fresh
# seeds (101..120), paired.
base: ../beyond/dryden_helix.yaml
set: {simulation.duration: 5.0, controller.k1: {default: 1.0}, controller.k2: {default: 1.0},
      controller.lambda: {default: 1.0}}
parameters:
  controller.k1.z: {bounds: [0.1, 5.0], scale: log}
  controller.k2.z: {bounds: [0.1, 10.0], scale: log}
  controller.lambda.z: {bounds: [0.1, 10.0], scale: log}
seeds: 8
objective: tracking.z.ISE
aggregate: mean
constraints: ["control.U1.max_abs <= 20"]
algorithm: {name: cmaes, population: 16, generations: 20, seed: 1}
