base: ../../configs/case3.yaml
parameters: {controller.k1: [0.1, 4]}
seeds: 2
objective: tracking.z.ISE
aggregate: median
