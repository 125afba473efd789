base: ../../configs/case3.yaml
set: {controller.k1: 2}
parameters:
  controller.k1: [0.1, 4]
objective: tracking.z.ISE
