base: ../../configs/case3.yaml
parameters:
  controller.boundary_layer: {bounds: [0.001, 1], scale: logarithmic}
objective: tracking.z.ISE
