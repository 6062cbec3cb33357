# [project, issue 12] Too little authority: the four vertical thrusters (T5-T8) fall to 15 % at 20 s. Full rank
# still (B·Ê keeps every direction), but 4 × 0.15 × 150 N = 90 N of heave cannot hold a vehicle 125 N heavy in
# water, nor the ring's roll and pitch trim: no command within ±150 N delivers the depth, roll and pitch the reference
# needs. The controller's authority check declares those axes short (ControllerStatus.short_axes, the monitor's
# unreachable alarm); with --active it gives them up (given_up_axes) and keeps yaw, surge and sway, on the horizontal
# four.
scenario: weak-vertical
duration_s: 60
faults:
  - {thruster: 5, kind: effectiveness, value: 0.15, start_s: 20}
  - {thruster: 6, kind: effectiveness, value: 0.15, start_s: 20}
  - {thruster: 7, kind: effectiveness, value: 0.15, start_s: 20}
  - {thruster: 8, kind: effectiveness, value: 0.15, start_s: 20}
