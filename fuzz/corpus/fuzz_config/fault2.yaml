# Paper fault 2 (gradual): at t ≥ 20 s, E = (1 − (t−20)/600) I, clamped ≥ 0 — every thruster
# loses effectiveness linearly, reaching zero at 620 s.
scenario: fault2
duration_s: 150
faults:
  - {thruster: all, kind: effectiveness, value: 0.0, start_s: 20, ramp_s: 600}
