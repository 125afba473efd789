name: bad
simulation: {duration: 0.01}
reference: {x: {ofset: 1.0}}
