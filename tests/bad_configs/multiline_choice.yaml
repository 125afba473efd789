name: bad
simulation: {duration: 0.01, integrator: "rk4\nsecond line"}
