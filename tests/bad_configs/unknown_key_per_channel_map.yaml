name: bad
simulation: {duration: 0.01}
controller: {k2: {default: 1.0, zz: 2.0}}
