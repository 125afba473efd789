name: bad
simulation: {duration: .inf}
