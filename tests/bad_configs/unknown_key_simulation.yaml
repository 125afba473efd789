name: bad
simulation: {durration: 0.01}
