base: ../../configs/case3.yaml
objective: tracking.z.ISE
