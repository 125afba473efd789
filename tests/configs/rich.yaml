# Every form SPEC §10 accepts, used by test_scenario_yaml.
name: rich-case.v2+x
description: "all forms"
simulation:
  duration: 2.0
  dt: 1.0e-3
  integrator: euler
vehicle:
  mass: 1.5
  gravity: 9.80665
  inertia: [0.01, 0.02, 0.03]
  arm_length: 0.25
  coupling: as_printed
  horizontal: virtual
initial_state: {x: 0.5, dz: -0.1}
reference:
  phi: {sines: [{amplitude: 0.1, omega: 0.4}]}
  theta: {sines: [{amplitude: 0.05, omega: 0.4, phase: 1.5707963267948966}]}
  z: {slope: 0.5}
disturbance:
  all: {sines: [{amplitude: 1.3, frequency: 0.5}]}
  z: {offset: -0.2}
controller:
  lambda: [1, 2, 3, 4, 5, 6]
  k1: {default: 1.5, z: 2}
  k2: 0.5
  switching: tanh
  boundary_layer: 0.05
  compensation: false
  feedback: true_state
observer:
  lambda: {psi: 20}
  alpha: 9
  filter_tau: 0.05
  initial: zero
output:
  file: out/rich.h5
  every: 4
  trajectory: false
