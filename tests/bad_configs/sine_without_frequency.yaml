name: bad
simulation: {duration: 0.01}
disturbance: {all: {sines: [{amplitude: 1.3}]}}
