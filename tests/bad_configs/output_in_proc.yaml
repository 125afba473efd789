name: bad
simulation: {duration: 0.01}
output: {file: /proc/quadsim.h5}
