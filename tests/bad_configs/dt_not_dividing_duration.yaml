name: bad
simulation: {duration: 1.0, dt: 3.0e-4}
