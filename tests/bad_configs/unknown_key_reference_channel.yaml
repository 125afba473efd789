name: bad
simulation: {duration: 0.01}
reference: {roll: {offset: 0.1}}
