name: bad
simulation: {duration: 15, dt: 1.0e-300}
output: {trajectory: false}
