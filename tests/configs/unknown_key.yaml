name: typo
controller:
  lambda: 1.0
  k11: 0.8
