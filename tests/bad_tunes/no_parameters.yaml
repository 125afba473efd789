base: ../../configs/case3.yaml
parameters: {}
objective: tracking.z.ISE
