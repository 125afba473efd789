name: bad
simulation: {duration: 0.01}
controller: {k1: [1, 2, 3]}
