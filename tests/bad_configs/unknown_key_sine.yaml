name: bad
simulation: {duration: 0.01}
disturbance:
  all:
    sines: [{amplitude: 1.3, omega: 0.5, phse: 0}]
