name: bad
simulation: {duration: 0.01}
reference: &loop {x: *loop}
