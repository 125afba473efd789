name: bad
simulation: {duration: 1.0, dt: 1.0e-3}
observer: {filter_tau: 1.0e-3}
