name: bad
simulation: {duration: 0.5, dt: 2.0}
