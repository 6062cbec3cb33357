# auv-bridge in front of a thruster board speaking the plain framed serial protocol
# (docs/thruster-board-protocol.md), e.g. on a USB serial adapter:
#   deploy/launch.sh --plant bridge --bridge-config bridge/config/board.yaml --nav-replay RUN/timeseries.csv --arm ...
# Keys: bridge/README.md ("The bridge's configuration"). Measure your thrusters and write your own
# calibration before trusting thrust figures (README: "Calibrating a thruster curve").
calibration: t200.yaml     # relative to this file
command_timeout_s: 0.1     # neutral when the newest command is older (s)
rate_hz: 100               # set-points sent per second; the board answers each
device:
  protocol: board
  board_id: 1
  timeout_s: 0.1           # the board is lost without a valid reply for this long (s)
  link: {serial: {port: /dev/serial/by-id/usb-thruster-board, baud: 115200}}
