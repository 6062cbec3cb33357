# Fleet test, vehicle 2: the helix, thruster 3 dead from 1 s (silent): its applied thrust is 0 from then on.
scenario: fleet-dead
duration_s: 10
faults:
  - {thruster: 3, kind: dead, start_s: 1, announced: false}
