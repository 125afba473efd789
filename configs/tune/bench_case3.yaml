# scripts/bench.sh's tuning row: CMA-ES, a population of 16 for 10 generations
# (176 candidates with the initial population), over case 3's gains on 3 s runs.
base: ../case3.yaml
set: {simulation.duration: 3.0}
parameters:
  controller.k1: {bounds: [0.1, 5.0], scale: log}
  controller.k2: {bounds: [0.1, 10.0], scale: log}
  controller.lambda: {bounds: [0.1, 10.0], scale: log}
objective: tracking.z.ISE
algorithm: {name: cmaes, population: 16, generations: 10, seed: 1}
