# Case 4 of the paper: case 3 with the discontinuous sign replaced by tanh(s/eps).
# Tracking stays close to case 3 while the control total variation (chattering)
# drops by two orders of magnitude (paper Table 5).
# Not from the paper (SPEC §11): the disturbance amplitude 1.3 (the paper prints
# 10, which breaks its own observer condition B = 8 > amplitude and gives errors
# ~1e3 times its tables; 1.3 matches them), the filter time constant tau = 0.065 s
# (SPEC's value for the paper's Case 2 FIT of 96.56 %), and g = 9.81.
# Also not from the paper: the frequencies 0.6 ... 1.1 rad/s as in case 3, and
# the tanh boundary layer eps = 0.1.
name: case4
description: "Paper case 4: as case 3 with tanh(s/0.1) switching"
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
disturbance:                     # 1.3 sin(w_i t), w = 0.6 ... 1.1 rad/s
  phi:   {sines: [{amplitude: 1.3, omega: 0.6}]}
  theta: {sines: [{amplitude: 1.3, omega: 0.7}]}
  psi:   {sines: [{amplitude: 1.3, omega: 0.8}]}
  x:     {sines: [{amplitude: 1.3, omega: 0.9}]}
  y:     {sines: [{amplitude: 1.3, omega: 1.0}]}
  z:     {sines: [{amplitude: 1.3, omega: 1.1}]}
controller:
  lambda: 1.0
  k1: 1.0                         # below the disturbance amplitude 1.3, as the paper intends
  k2: 1.0
  switching: tanh
  boundary_layer: 0.1
  compensation: true
  feedback: observer
observer:
  lambda: 16.0                    # the paper's Gamma
  alpha: 8.0                      # the paper's B
  filter_tau: 0.065
  initial: measured
