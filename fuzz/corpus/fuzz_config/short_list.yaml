controller:
  k1: [1, 2, 3]
