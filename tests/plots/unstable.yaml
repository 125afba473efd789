# Diverges on purpose (quadsim exits 3 and writes what it had): every gain at zero,
# no compensation, and a constant roll disturbance of 50 rad/s^2 tip the vehicle
# over within about 0.25 s.
name: unstable
simulation: {duration: 1.0}
controller: {lambda: 0, k1: 0, k2: 0, compensation: false}
disturbance: {phi: {offset: 50}}
