name: {first: bad}
simulation: {duration: 0.01}
