# Example: thruster 2 freezes at +40 N at 30 s (a jammed propeller or a stuck driver).
scenario: stuck
duration_s: 120
faults:
  - {thruster: 2, kind: stuck, value: 40.0, start_s: 30}
