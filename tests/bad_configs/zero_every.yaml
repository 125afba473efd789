name: bad
simulation: {duration: 0.01}
output: {every: 0}
