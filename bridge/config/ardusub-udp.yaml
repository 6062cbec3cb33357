# auv-bridge in front of an ArduSub autopilot over UDP (a companion computer's MAVLink router),
# RC_CHANNELS_OVERRIDE passthrough: set SERVOn_FUNCTION = 50 + n (RCINn) on each thruster output and
# SYSID_MYGCS to our sysid (bridge/README.md, "Pointing it at a real autopilot"), propellers off first.
#   deploy/launch.sh --plant bridge --bridge-config bridge/config/ardusub-udp.yaml --nav-replay RUN/timeseries.csv --arm ...
calibration: t200.yaml
command_timeout_s: 0.1
rate_hz: 50
device:
  protocol: mavlink
  message: rc_override          # or actuator_target (PX4 before v1.14)
  sysid: 1
  compid: 191
  target_sysid: 1
  target_compid: 1
  timeout_s: 3
  output_tolerance_us: 5
  channel: [1, 2, 3, 4, 5, 6, 7, 8]
  servo: [1, 2, 3, 4, 5, 6, 7, 8]
  link: {udp: {local: "0.0.0.0:14551", remote: "192.168.2.2:14550"}}
