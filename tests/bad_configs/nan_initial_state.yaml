name: bad
simulation: {duration: 0.01}
initial_state: {x: .NaN}
