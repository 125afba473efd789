name: bad
simulation: {duration: 0.01}
vehicle: {mas: 1.4}
