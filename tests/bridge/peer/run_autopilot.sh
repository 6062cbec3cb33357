#!/usr/bin/env bash
# The MAVLink device against node-mavlink playing the autopilot over UDP on 127.0.0.1
# (ctest: bridge_mavlink_autopilot, label bridge).
#   run_autopilot.sh DRIVER_EXE CALIBRATION.yaml WORK_DIR
# For each set-point message (rc_override, actuator_target): starts autopilot.js, reads the UDP
# port it bound from its first line of output, runs the driver against it, then closes the
# peer's stdin (its cue to check the totals) and waits for it. No fixed sleeps: the port is read
# with a timeout, every other wait is the programs' own, on datagrams.
# Exit 0: passed; 1: a check failed on either side; 77: skipped (no node/npm, registry unreachable).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 3 ] || { echo "usage: run_autopilot.sh DRIVER_EXE CALIBRATION.yaml WORK_DIR" >&2; exit 2; }
driver=$1 calibration=$2 work=$3
status=0  # 1 once either side of either run failed
. "$here/install.sh"
install_peer "$work"
for message in rc_override actuator_target; do
  steps="$work/steps-$message.json"
  rm -f "$steps"
  coproc PEER { NODE_PATH="$work/node_modules" exec node "$here/autopilot.js" "$steps"; }
  peer_pid=$PEER_PID peer_out=${PEER[0]} peer_in=${PEER[1]}
  word="" port=""
  if ! read -r -t 30 word port <&"$peer_out" || [ "$word" != port ]; then
    echo "run_autopilot: the peer did not report its port" >&2
    kill "$peer_pid" 2>/dev/null
    wait "$peer_pid" 2>/dev/null
    exit 1
  fi
  echo "run_autopilot: $message against node-mavlink on 127.0.0.1:$port"
  "$driver" --message "$message" --remote "127.0.0.1:$port" --calibration "$calibration" --json "$steps"
  driver_status=$?
  exec {peer_in}>&-
  wait "$peer_pid"
  peer_status=$?
  echo "run_autopilot: $message: driver exit $driver_status, peer exit $peer_status"
  [ "$driver_status" -eq 0 ] && [ "$peer_status" -eq 0 ] || status=1
done
exit "$status"
