name: bad
simulaton: {duration: 0.01}
