# Batches: 2 switching laws x continuous or sampled control x 11 gains = 44 short
# runs of case 3. The runs of each switching law and sample time share a batch
# key (11 runs: a batch of 8 lanes and one of 3, or six of 2 with --lanes 2).
# Every file and row must be the same with --lanes 1.
base: ../../configs/case3.yaml
set: {simulation.duration: 0.2, output.every: 20}
grid:
  controller.switching: [sign, tanh]
  controller.sample_time: [0.0, 0.01]
  controller.k1: {linspace: [0.5, 3.0, 11]}
