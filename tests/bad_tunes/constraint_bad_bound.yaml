base: ../../configs/case3.yaml
parameters: {controller.k1: [0.1, 4]}
objective: tracking.z.ISE
constraints: ["control.U1.max_abs <= twenty"]
