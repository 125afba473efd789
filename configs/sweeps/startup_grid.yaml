# 20 one-second runs of case 3 (a 5 x 4 grid over k1 and k2) to compare a shell
# loop of single `quadsim` processes with one in-process sweep (start-up,
# scripts/bench.sh):
#
#   build/quadsim sweep configs/sweeps/startup_grid.yaml --metrics-only -j 1 -q -o /tmp/grid
#   for k1 in 0.5 1 1.5 2 2.5; do for k2 in 0.5 1 2 4; do
#     build/quadsim configs/case3.yaml --set simulation.duration=1 --set controller.k1=$k1 \
#       --set controller.k2=$k2 --no-trajectory -q -o /tmp/grid/run.h5; done; done
base: ../case3.yaml
set: {simulation.duration: 1.0}
grid:
  controller.k1: [0.5, 1.0, 1.5, 2.0, 2.5]
  controller.k2: [0.5, 1.0, 2.0, 4.0]
