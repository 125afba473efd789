base: ../../configs/case3.yaml
set: {simulation.duration: -1}
parameters: {controller.k1: [0.1, 4]}
objective: tracking.z.ISE
