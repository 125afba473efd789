name: bad
simulation: {duration: 0.01}
disturbance: {z: {sines: [{amplitude: -.Inf, omega: 0.5}]}}
