name: bad
simulation: {duration: 0.01}
controller: {switching: tanh, boundary_layer: 0}
