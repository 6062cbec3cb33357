# Fleet test, vehicle 3: another path (hold a point, not the helix) and thruster 5 stuck at +40 N from 1 s.
scenario: fleet-hold
duration_s: 10
reference:
  kind: setpoint
  setpoint: [0.5, -1, 1.5, 0, 0, 0]
faults:
  - {thruster: 5, kind: stuck, value: 40, start_s: 1, announced: false}
