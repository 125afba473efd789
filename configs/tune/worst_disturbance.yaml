# A worst-case search (falsification): the sinusoidal z disturbance of case 3's
# amplitude 1.3 whose frequency (0.1 to 20 rad/s) and phase (0 to 2 pi) hurt
# the z tracking most, with the observer's compensation on (case 3).
# worst_disturbance_uncompensated.yaml is the same search without it.
#
#   build/quadsim tune configs/tune/worst_disturbance.yaml -j 2
base: ../case3.yaml
parameters:
  disturbance.z.sines.0.omega: {bounds: [0.1, 20.0], scale: log}
  disturbance.z.sines.0.phase: [0.0, 6.283185307179586]
objective: tracking.z.ISE
direction: maximize
algorithm: {name: cmaes, population: 16, generations: 20, seed: 1}
