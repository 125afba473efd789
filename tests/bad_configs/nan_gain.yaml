name: bad
simulation: {duration: 0.01}
controller: {k1: .nan}
