# Blue Robotics T200 with its Basic ESC at 16 V: an APPROXIMATE thrust curve, read off the
# published 16 V performance chart (bluerobotics.com, T200 "Technical Details" and its
# public performance data, September 2019: about 5.25 kgf forward at 1900 µs and 4.1 kgf in
# reverse at 1100 µs, no thrust within ±25 µs of 1500 µs), converted with 1 kgf = 9.80665 N
# and rounded. Good enough to run the stack; measure your own thrusters before trusting a
# figure (docs: how to calibrate a thruster curve). Keys, units and ranges: the field list in
# io/include/auv/io/calibration.hpp.
thruster:
  neutral_us: 1500
  dead_band_us: 25        # the ESC's band 1475..1525 µs
  min_us: 1100
  max_us: 1900
  slew_us_per_s: 4000     # full reverse to full forward in 0.2 s
  reversed: false
  # [thrust N, pulse width µs, rpm], from the dead band outwards. The rpm column is APPROXIMATE too,
  # and rougher than the thrust: shaped as thrust ∝ rpm² (a propeller's law) through about 3700 rpm
  # at full forward and 3650 rpm at full reverse (the order of the 16 V chart's RPM curve), rounded
  # to 10 rpm. It turns a board's measured rpm into an estimated thrust (rpm_to_thrust); measure
  # it with the thrust (an optical tachometer or the ESC's telemetry) before trusting that estimate.
  forward: [[0.59, 1540, 400], [1.77, 1560, 690], [5.39, 1600, 1200], [11.47, 1650, 1750],
            [18.63, 1700, 2230], [27.16, 1750, 2690], [36.58, 1800, 3120], [44.03, 1850, 3420],
            [51.48, 1900, 3700]]
  reverse: [[-0.49, 1460, -400], [-1.47, 1440, -700], [-4.41, 1400, -1210], [-9.22, 1350, -1750],
            [-15.00, 1300, -2230], [-21.57, 1250, -2670], [-28.64, 1200, -3080], [-34.81, 1150, -3400],
            [-40.21, 1100, -3650]]
# Thrusters that differ, by number (1..8), e.g. one mounted backwards:
#   thrusters:
#     - {id: 3, reversed: true}
