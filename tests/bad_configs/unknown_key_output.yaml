name: bad
simulation: {duration: 0.01}
output: {evry: 5}
