name: bad
simulation: {duration: 0.01}
name: again
