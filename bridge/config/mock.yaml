# auv-bridge with a mock device: nothing behind it, it reports as output what it is sent (like
# ros2_control's mock_components). A dry run of the stack with the bridge in the plant's place:
#   deploy/launch.sh --plant bridge --bridge-config bridge/config/mock.yaml --nav-replay RUN/timeseries.csv --arm ...
# Keys: bridge/README.md ("The bridge's configuration").
calibration: t200.yaml     # relative to this file
command_timeout_s: 0.1     # neutral when the newest command is older (s)
rate_hz: 50                # pulse widths sent per second
device:
  protocol: mock
