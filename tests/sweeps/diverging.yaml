# Run 1 diverges (a 50 rad/s^2 offset on every channel without compensation,
# SPEC §5.3) and must be a row with status "diverged", not the end of the sweep.
base: ../../configs/case2.yaml
set: {simulation.duration: 0.5, controller.compensation: false}
grid:
  disturbance.all.offset: [0.0, 50.0, 0.5]
