name: bad
simulation: {duration: 0.01, dt: 0}
