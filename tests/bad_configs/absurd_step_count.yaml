name: bad
simulation: {duration: 1.0e300}
output: {trajectory: false}
