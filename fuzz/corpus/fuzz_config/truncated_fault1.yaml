# Paper fault 1 (abrupt): at t ≥ 20 s, E = diag(0.83, 1, 0.83, 1, 1, 1, 1, 1).
scenario: fault1
duration_s: 150
faults