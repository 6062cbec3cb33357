# Issue 12's FDI case: vertical thruster 6 delivers 20 N more than told from 20 s (a bias, not a
# loss of effectiveness: active FTC must do no worse than passive).
scenario: bias-t6
duration_s: 120
faults:
  - {thruster: 6, kind: bias, value: 20.0, start_s: 20, announced: false}
