name: bad
simulation: {duration: 1000}
