simulation: {duration: 0.01}
