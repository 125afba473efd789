base: ../../configs/case3.yaml
parameters:
  controller.kone: [0.1, 4]
objective: tracking.z.ISE
