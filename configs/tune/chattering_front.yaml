# Tracking against chattering (SPEC §14): the Pareto front of the x tracking
# ISE against the total variation of ux, over k1 and the boundary layer of tanh
# switching, on case 3. Sign switching is the limit of a vanishing boundary
# layer; its point (the paper's k1 = 1) is `quadsim run configs/case3.yaml`.
#
#   build/quadsim tune configs/tune/chattering_front.yaml -j 2
#   /usr/bin/python3 scripts/plot_tune.py results/tune-chattering_front
base: ../case3.yaml
set: {controller.switching: tanh}
parameters:
  controller.k1: {bounds: [0.2, 5.0], scale: log}
  controller.boundary_layer: {bounds: [1.0e-4, 1.0], scale: log}
objectives: [tracking.x.ISE, control.ux.total_variation]
algorithm: {name: nsga2, population: 32, generations: 20, seed: 1}
