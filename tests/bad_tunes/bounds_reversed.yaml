base: ../../configs/case3.yaml
parameters:
  controller.k1: [4, 0.1]
objective: tracking.z.ISE
