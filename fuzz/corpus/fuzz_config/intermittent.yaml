# Example: thruster 7 drops to 20 % effectiveness for half of every 2 s from 30 s to 70 s.
scenario: intermittent
duration_s: 120
faults:
  - {thruster: 7, kind: intermittent, value: 0.2, start_s: 30, duration_s: 40, period_s: 2.0}
