base: ../../configs/case3.yaml
set: {output.file: x.h5}
parameters:
  controller.k1: [0.1, 4]
objective: tracking.z.ISE
