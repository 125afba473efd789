# Case 2 of the paper: the same loop WITH the super-twisting observer's disturbance
# estimate fed back. Same gains as case 1; tracking improves by one to three
# orders of magnitude on phi, theta, psi and z and the observer reconstructs the
# disturbance with FIT near 96.5 % (paper Table 3).
# Not from the paper (SPEC §11): the disturbance amplitude 1.3 (the paper prints
# 10, which breaks its own observer condition B = 8 > amplitude and gives errors
# ~1e3 times its tables; 1.3 matches them), the filter time constant tau = 0.065 s
# (SPEC's value for the paper's Case 2 FIT of 96.56 %), and g = 9.81.
name: case2
description: "Paper case 2: BSMC with STO compensation, 1.3 sin(0.5 t) on all channels"
simulation: {duration: 15.0, dt: 1.0e-4, integrator: rk4}
vehicle:
  mass: 1.4
  gravity: 9.81
  inertia: [0.0116, 0.0116, 0.0232]
  arm_length: 1.0
initial_state: {}                 # at rest at the origin
reference:
  phi:   {sines: [{amplitude: 0.1, omega: 0.4}]}                      # 0.1 sin(0.4 t)
  theta: {sines: [{amplitude: 0.05, omega: 0.4, phase: 1.5707963267948966}]}  # 0.05 cos(0.4 t)
  psi:   {sines: [{amplitude: 0.5235987755982988, omega: 0.6}]}       # (pi/6) sin(0.6 t)
  x:     {sines: [{amplitude: 1.0, omega: 1.0}]}                      # sin(t)
  y:     {sines: [{amplitude: 1.0, omega: 1.0, phase: 1.5707963267948966}]}   # cos(t)
  z:     {slope: 0.5}                                                 # 0.5 t
disturbance:
  all: {sines: [{amplitude: 1.3, omega: 0.5}]}   # 1.3 sin(0.5 t) on every channel
controller:
  lambda: 1.0
  k1: 1.0                         # below the disturbance amplitude 1.3, as the paper intends
  k2: 1.0
  switching: sign
  boundary_layer: 0.1
  compensation: true
  feedback: observer
observer:
  lambda: 16.0                    # the paper's Gamma
  alpha: 8.0                      # the paper's B
  filter_tau: 0.065
  initial: measured
