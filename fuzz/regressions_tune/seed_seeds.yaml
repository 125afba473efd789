base: case3.yaml
parameters: {controller.k1: [0.1, 4]}
seeds: 8
objective: tracking.z.ISE
aggregate: max
constraints: ["control.U1.max_abs <= 20", "disturbance.z.FIT >= 90"]
algorithm: {name: sade, population: 7, generations: 2, seed: 4294967295}
