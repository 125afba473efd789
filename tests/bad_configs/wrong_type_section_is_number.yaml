name: bad
simulation: 5
