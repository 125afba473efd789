name: bad
simulation: {duration: 0.01}
vehicle: {inertia: [0.0116, -0.0116, 0.0232]}
