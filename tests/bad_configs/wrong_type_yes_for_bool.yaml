name: bad
simulation: {duration: 0.01}
controller: {compensation: yes}
