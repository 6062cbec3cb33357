# Issue 12's FDI case: horizontal thruster 1 dies silently at 20 s. Passive FTC never gets back into
# the pose band; --active recovers from telemetry, --active --fdi from the motion alone.
scenario: dead-t1
duration_s: 90
faults:
  - {thruster: 1, kind: dead, start_s: 20, announced: false}
