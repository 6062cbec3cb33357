# Example: vertical thruster 6 dies at 30 s and is not announced (the controller is not told).
scenario: dead
duration_s: 120
faults:
  - {thruster: 6, kind: dead, start_s: 30, announced: false}
