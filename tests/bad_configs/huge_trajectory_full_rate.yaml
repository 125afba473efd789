name: bad
simulation: {duration: 1000}
output: {every: 1}
