base: ../../configs/case3.yaml
parameters:
  controller.boundary_layer: {bounds: [0, 1], scale: log}
objective: tracking.z.ISE
