name: bad
simulation: {duration: 0.01}
controller:
  k11: 0.8
