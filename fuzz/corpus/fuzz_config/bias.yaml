# Example: thruster 4 gains a +15 N bias, ramping in over 5 s from 30 s.
scenario: bias
duration_s: 120
faults:
  - {thruster: 4, kind: bias, value: 15.0, start_s: 30, ramp_s: 5}
