base: ../../configs/case3.yaml
parameters:
  controller.k1: [0.1]
objective: tracking.z.ISE
