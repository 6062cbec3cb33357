# ODIN's emulated thrusters (issue 11, item 5): NOT a measured curve. The T200 curve of t200.yaml
# (Blue Robotics T200 at 16 V, read off the published chart) with every thrust multiplied by
# 150 / 51.48 = 2.9138, so that full forward (1900 µs) gives ODIN's 150 N saturation, and rounded to
# 0.01 N. One factor for both sides keeps the T200's shape and its forward/reverse asymmetry:
# full reverse (1100 µs) gives only −117.16 N, where the controller assumes −150 N. Widths, dead
# band (±25 µs) and slew (4000 µs/s) are the T200's. What this does to fault1: docs/hardware-emulation.md.
# The plant emulator reads it through plant.thruster_response.calibration; a bridge could drive a
# thruster with it as well. Keys, units and ranges: io/include/auv/io/calibration.hpp.
thruster:
  neutral_us: 1500
  dead_band_us: 25        # the ESC's band 1475..1525 µs
  min_us: 1100
  max_us: 1900
  slew_us_per_s: 4000     # full reverse to full forward in 0.2 s
  reversed: false
  # [thrust N, pulse width µs], from the dead band outwards: t200.yaml × 2.9138
  forward: [[1.72, 1540], [5.16, 1560], [15.71, 1600], [33.42, 1650], [54.28, 1700],
            [79.14, 1750], [106.59, 1800], [128.29, 1850], [150.00, 1900]]
  reverse: [[-1.43, 1460], [-4.28, 1440], [-12.85, 1400], [-26.86, 1350], [-43.71, 1300],
            [-62.85, 1250], [-83.45, 1200], [-101.43, 1150], [-117.16, 1100]]
