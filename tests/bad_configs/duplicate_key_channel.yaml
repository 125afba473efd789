name: bad
simulation: {duration: 0.01}
controller: {k1: {phi: 1.0, phi: 2.0}}
