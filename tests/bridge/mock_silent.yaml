# bridge_same_controller: the mock device goes silent 4 s after its first non-neutral send, for 2 s.
calibration: ../../bridge/config/t200.yaml
command_timeout_s: 0.1
rate_hz: 100
device:
  protocol: mock
  silent_after_s: 4
  silent_for_s: 2
