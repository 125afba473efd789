name: bad
simulation: {duration: 0.01}}
