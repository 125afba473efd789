base: ../../configs/case3.yaml
parameters: {controller.k1: [0.1, 4]}
seeds: 0
objective: tracking.z.ISE
