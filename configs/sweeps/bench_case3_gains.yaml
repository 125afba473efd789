# scripts/bench.sh's batch rows: 4 x 4 x 4 = 64 runs of case 3 (15 s each) over
# its gains, one structure, so in batches of the widest lanes the CPU runs.
# The metrics-only rows pass --metrics-only; the trajectory row keeps each run's
# trajectory at every 10th step.
#
#   build/quadsim sweep configs/sweeps/bench_case3_gains.yaml --metrics-only -j 1
#   build/quadsim sweep configs/sweeps/bench_case3_gains.yaml --metrics-only -j 1 --lanes 1
base: ../case3.yaml
set: {output.every: 10}
grid:
  controller.k1: [0.5, 1.0, 2.0, 4.0]
  controller.k2: [0.5, 1.0, 2.0, 4.0]
  controller.lambda: [0.5, 1.0, 2.0, 4.0]
