# Two short runs, then two long ones (200 s of simulated time, about half a
# second of CPU each): the SIGINT test stops the sweep inside run 2 with -j 1.
# A sparse trajectory keeps the files small.
base: ../../configs/case2.yaml
set: {output.every: 1000}
grid:
  simulation.duration: [1.0, 1.0, 200.0, 200.0]
