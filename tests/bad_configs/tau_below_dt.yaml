name: bad
simulation: {duration: 0.01}
observer: {filter_tau: 1.0e-5}
