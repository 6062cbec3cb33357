# Issue 12's FDI case: vertical thruster 5 freezes at +50 N at 20 s, whatever it is told.
scenario: stuck-t5
duration_s: 120
faults:
  - {thruster: 5, kind: stuck, value: 50.0, start_s: 20, announced: false}
