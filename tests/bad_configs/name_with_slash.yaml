name: ../escape
simulation: {duration: 0.01}
