name: bad
simulation: {duration: 1.0e6}
