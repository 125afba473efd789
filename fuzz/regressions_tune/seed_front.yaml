base: case3.yaml
set: {controller.switching: tanh}
parameters:
  controller.k1: [0.2, 3.0]
  controller.boundary_layer: {bounds: [1.0e-3, 1.0], scale: log}
objectives: [tracking.x.ISE, control.ux.total_variation]
algorithm: {name: nsga2, population: 8, generations: 3}
