base: ../../configs/case3.yaml
parameters:
  controller.switching: [0, 1]
objective: tracking.z.ISE
