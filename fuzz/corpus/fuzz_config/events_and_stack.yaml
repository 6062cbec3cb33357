faults:
  - {thruster: all, kind: intermittent, value: 0.2, start_s: 30, duration_s: 40, period_s: 2}
  - {thruster: 4, kind: bias, value: 15, start_s: 30, ramp_s: 5, announced: false}
stack: {vehicle_id: 3, command_timeout_s: 0.5}
