name: bad
simulation: {duration: 0.01}
controller:
  k1: 1.0
  k1: 2.0
