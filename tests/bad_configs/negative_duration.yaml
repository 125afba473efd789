name: bad
simulation: {duration: -15}
