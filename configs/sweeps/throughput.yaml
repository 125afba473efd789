# 100 full-length runs (15 s of case 2, compensation on: none diverges) to
# measure sweep throughput in runs per second (README "Parameter sweeps"):
#
#   build/quadsim sweep configs/sweeps/throughput.yaml --metrics-only -j 1 -o /tmp/tp1
#   build/quadsim sweep configs/sweeps/throughput.yaml --metrics-only -j 2 -o /tmp/tp2
base: ../case2.yaml
grid:
  controller.k1: {linspace: [0.25, 3.0, 10]}
  disturbance.all.sines.0.amplitude: {linspace: [0.5, 3.0, 10]}
