name: bad
simulation: {duration: 0.01}
initial_state: {vx: 0.5}
