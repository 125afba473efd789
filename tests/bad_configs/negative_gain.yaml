name: bad
simulation: {duration: 0.01}
observer: {alpha: -8}
