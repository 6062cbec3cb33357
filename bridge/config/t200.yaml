# Blue Robotics T200 with its Basic ESC at 16 V: an APPROXIMATE thrust curve, read off the
# published 16 V performance chart (bluerobotics.com, T200 "Technical Details" and its
# public performance data, September 2019: about 5.25 kgf forward at 1900 µs and 4.1 kgf in
# reverse at 1100 µs, no thrust within ±25 µs of 1500 µs), converted with 1 kgf = 9.80665 N
# and rounded. Good enough to run the stack; measure your own thrusters before trusting a
# figure (docs: how to calibrate a thruster curve). Keys, units and ranges: the field list in
# bridge/include/auv/bridge/calibration.hpp.
thruster:
  neutral_us: 1500
  dead_band_us: 25        # the ESC's band 1475..1525 µs
  min_us: 1100
  max_us: 1900
  slew_us_per_s: 4000     # full reverse to full forward in 0.2 s
  reversed: false
  # [thrust N, pulse width µs], from the dead band outwards
  forward: [[0.59, 1540], [1.77, 1560], [5.39, 1600], [11.47, 1650], [18.63, 1700],
            [27.16, 1750], [36.58, 1800], [44.03, 1850], [51.48, 1900]]
  reverse: [[-0.49, 1460], [-1.47, 1440], [-4.41, 1400], [-9.22, 1350], [-15.00, 1300],
            [-21.57, 1250], [-28.64, 1200], [-34.81, 1150], [-40.21, 1100]]
# Thrusters that differ, by number (1..8), e.g. one mounted backwards:
#   thrusters:
#     - {id: 3, reversed: true}
