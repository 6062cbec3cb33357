# bridge_same_controller: a bridge config with a typo (launch.sh must refuse it before starting anything).
calibration: ../../bridge/config/t200.yaml
device:
  protocol: mock
  silent: 3
