base: ../../configs/case3.yaml
parameters: {controller.k1: [0.1, 4]}
objectives: [tracking.z.ISE, tracking.x.ISE, control.U1.total_variation]
