name: bad
simulation: {duration: 0.01}
disturbance:
  all: {offset: 0.1}
  phi: {offset: 0}
  theta: {offset: 0}
  psi: {offset: 0}
  x: {offset: 0}
  y: {offset: 0}
  z: {offset: 0}
