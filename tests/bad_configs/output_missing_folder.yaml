name: bad
simulation: {duration: 0.01}
output: {file: no/such/folder/r.h5}
