name: bad
simulation: {duration: 0.01}
controller: {k1: 1, k2: 2
