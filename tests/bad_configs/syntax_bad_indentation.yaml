name: bad
simulation:
  duration: 1
    dt: 1.0e-4
