# scripts/bench.sh's attitude row: configs/beyond/helix_attitude.yaml (attitude
# mode, 15 s) with rotor dynamics (SPEC §13.2), 4 x 4 x 4 = 64 runs over its
# gains, the boundary layer and the command filter.
#
#   build/quadsim sweep configs/sweeps/bench_attitude_rotors.yaml --metrics-only -j 1
base: ../beyond/helix_attitude.yaml
set: {actuators.model: rotors}
grid:
  controller.k1: [0.5, 1.0, 1.5, 2.0]
  controller.boundary_layer: [0.05, 0.1, 0.15, 0.2]
  controller.command_filter_omega: [30.0, 40.0, 50.0, 60.0]
