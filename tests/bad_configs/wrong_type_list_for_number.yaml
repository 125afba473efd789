name: bad
simulation: {duration: [1, 2]}
