base: ../../configs/case3.yaml
parameters:
  seed: [1, 100]
objective: tracking.z.ISE
