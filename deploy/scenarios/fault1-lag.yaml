# fault1 (the paper's abrupt fault: T1 and T3 at 83 % from 20 s) against thrusters that behave like
# real ones (issue 11, item 5; docs/hardware-emulation.md): the plant emulator puts every command
# through ODIN's emulated thrust curve (bridge/config/odin-thruster.yaml: the T200's shape scaled to
# 150 N, reverse only −117 N, whole-µs widths, 4000 µs/s width slew), a 5 N dead band and a 0.15 s
# first-order thrust lag. Offline: auv-sim run --scenario fault1-lag; the stack: launch.sh --scenario fault1-lag.
scenario: fault1-lag
duration_s: 150
plant:
  thruster_response:
    enabled: true
    calibration: ../../bridge/config/odin-thruster.yaml
    lag_s: 0.15
    dead_band_n: 5
faults:
  - {thruster: 1, kind: effectiveness, value: 0.83, start_s: 20}
  - {thruster: 3, kind: effectiveness, value: 0.83, start_s: 20}
