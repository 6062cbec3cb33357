# Example beyond recovery: horizontal thrusters 1 and 2 die together at 20 s, unannounced. T3 and T4
# alone span two of surge, sway and yaw, so one wrench direction (x and yaw together) is gone: no
# controller can follow the helix. With --active the rank guard declares the reference unreachable
# (ControllerStatus.unreachable_axes, the monitor's "unreachable" alarm), gives that direction up
# and keeps depth, roll and pitch; without it the allocation keeps asking the dead thrusters.
scenario: dead-pair
duration_s: 60
faults:
  - {thruster: 1, kind: dead, start_s: 20, announced: false}
  - {thruster: 2, kind: dead, start_s: 20, announced: false}
