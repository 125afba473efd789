name: bad
simulation: {duration: 0.01}
vehicle: {mass: 1e999}
