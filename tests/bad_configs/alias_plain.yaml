name: bad
simulation: {duration: 0.01}
reference:
  x: &shared {offset: 1.0}
  y: *shared
