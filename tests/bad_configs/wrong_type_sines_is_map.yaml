name: bad
simulation: {duration: 0.01}
disturbance: {x: {sines: {amplitude: 1.3, omega: 0.5}}}
