# fault1 (T1 and T3 at 83 % from 20 s) against thrusters at the slow end of what vehicles carry: a 0.3 s first-order
# lag, a 5 N dead band and ODIN's emulated curve (as fault1-lag, with twice its lag). The controller runs its robust
# mode (issue 12 item 4; docs/hardware-emulation.md):
# - thrusters.lag_s is the lag as calibrated, and controller.lag_compensation leads each command by
#   (τs + 1)/(ατs + 1), so the thrust follows the allocation with 0.2 × the lag;
# - the null-space dither (fdi.enabled: the motion estimator also runs) keeps the thrusters out of the dead band.
# Uncompensated this vehicle is lost (RMS 453 mm); in this mode it meets the paper's fault1 figure (recovery 8.5 s).
# The lag must be the calibrated one: compensating 0.3 s on a thruster without lag loses the vehicle too.
# thrusters.dead_band_n tells the motion estimator the calibrated dead band (with --active --fdi it allocates on ê).
scenario: fault1-robust
duration_s: 150
thrusters:
  lag_s: 0.3
  dead_band_n: 5
plant:
  thruster_response:
    enabled: true
    calibration: ../../bridge/config/odin-thruster.yaml
    lag_s: 0.3
    dead_band_n: 5
controller:
  lag_compensation:
    enabled: true
fdi:
  enabled: true
faults:
  - {thruster: 1, kind: effectiveness, value: 0.83, start_s: 20}
  - {thruster: 3, kind: effectiveness, value: 0.83, start_s: 20}
