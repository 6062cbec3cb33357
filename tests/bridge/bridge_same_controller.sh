#!/usr/bin/env bash
# The same controller binary in front of the bridge (issue 11): an emulator stack run in real time,
# then launch.sh --plant bridge with a mock device replaying that run's navigation, with the very
# same controller executable. Waits on the processes (the replay's end ends the run), never on sleeps.
#   bridge_same_controller.sh BIN_DIR REPO DOMAIN WORK_DIR FAKE_BOARD
set -uo pipefail
bin=$1 repo=$2 domain=$3 work=$4 fake_board=$5
launch="$repo/deploy/launch.sh"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf "$work"; mkdir -p "$work"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
duration=12
check "the emulator stack runs healthy in real time" \
  "$launch" --csv-topics --scenario healthy --mode realtime --duration "$duration" --out "$work/emu" --domain "$domain" --bin "$bin" --quiet
check "the emulator run has its track" test -s "$work/emu/timeseries.csv"
check "a bridge config that does not validate stops everything (exit 2, nothing started)" \
  bash -c '"$1" --scenario healthy --mode realtime --out "$2" --domain "$3" --bin "$4" --quiet --plant bridge \
             --bridge-config "$5" --nav-replay "$6" 2> "$2.err"; r=$?; cat "$2.err"; [ "$r" -eq 2 ] &&
           grep -q "device.silent: unknown key" "$2.err" && [ ! -e "$2/logs/controller.log" ]' _ \
  "$launch" "$work/bad" "$domain" "$bin" "$here/bad_bridge.yaml" "$work/emu/timeseries.csv"
wait_for_line() {  # file pattern timeout_s: true once the file holds the pattern (an event, polled)
  local i
  for ((i = 0; i < $3 * 20; i++)); do grep -q -- "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  echo "  no '$2' in $1 within $3 s"; return 1
}
"$launch" --csv-topics --scenario healthy --mode realtime --duration "$duration" --out "$work/bridge" --domain "$domain" \
  --bin "$bin" --quiet --plant bridge --bridge-config "$here/mock_silent.yaml" \
  --nav-replay "$work/emu/timeseries.csv" --arm &
launch_pid=$!
# While it runs: a disarm request for another vehicle is refused (the sender gets no confirmation).
check "the bridge runs" wait_for_line "$work/bridge/logs/bridge.log" "armed → running" 60
check "a disarm request for vehicle 2 gets no confirmation (exit 1)" \
  bash -c '! "$1" disarm --vehicle 2 --timeout 1 --domain "$2" --scenario healthy --requester wrong-vehicle' _ \
  "$bin/auv-bridge" "$domain"
check "the bridge refused it and said why" wait_for_line "$work/bridge/logs/bridge.log" \
  "refused disarm request 1 from 'wrong-vehicle': for vehicle 2, not 1" 5
wait "$launch_pid"; r=$?
check "the bridge stack ran, armed by request, on the replayed navigation (launch.sh exit 0)" test "$r" -eq 0
for f in binaries.txt logs/bridge.log logs/nav.log logs/controller.log topics/thruster_status.csv \
         topics/thruster_command.csv topics/vehicle_state.csv; do
  check "the bridge run has $f" test -s "$work/bridge/$f"
done
check "no plant ran in the bridge run" test ! -e "$work/bridge/logs/plant.log"
check "the bridge run's checks" /usr/bin/python3 "$here/check_bridge_run.py" "$work/emu" "$work/bridge"

# The same controller again, now with a real protocol behind the bridge: the thruster board over a
# pseudo-terminal (tests/bridge/fake_board.cpp checks every frame and answers with RPM, current,
# alive flags; thruster 3 reports fault code 7), unplugged for 1 s mid-run.
board_link="$work/board-tty"
sed "s|@CALIBRATION@|$repo/bridge/config/t200.yaml|; s|@PORT@|$board_link|" "$here/board_pty.yaml.in" > "$work/board.yaml"
"$fake_board" --link "$board_link" --calibration "$repo/bridge/config/t200.yaml" \
  --summary "$work/board-summary.json" --fault-thruster 3 --fault-code 7 --unplug-at 5 --unplug-for 1 \
  > "$work/fake_board.log" 2>&1 &
board_pid=$!
check "the fake board is plugged in" wait_for_line "$work/fake_board.log" "board 1 on" 10
"$launch" --csv-topics --scenario healthy --mode realtime --duration "$duration" --out "$work/board" --domain "$domain" \
  --bin "$bin" --quiet --plant bridge --bridge-config "$work/board.yaml" --nav-replay "$work/emu/timeseries.csv" --arm &
launch_pid=$!
check "the bridge runs the board" wait_for_line "$work/board/logs/bridge.log" "armed → running" 60
# Two conflicting navigation sources join the running stack, one after the other: another source id
# (stack.state_source_id 2), then a second writer of source 1. The controller refuses both, says so
# and keeps following the first; each intruder is stopped once the controller has said it.
printf 'stack:\n  state_source_id: 2\n' > "$work/other-source.yaml"
intrude() {  # scenario, the controller's log line that refuses it
  "$bin/auv-nav" replay --scenario "$1" --domain "$domain" --expect-readers 0 "$work/emu/timeseries.csv" \
    > "$work/intruder.log" 2>&1 &
  local ip=$!
  wait_for_line "$work/board/logs/controller.log" "$2" 10; local r=$?
  kill -TERM "$ip" 2>/dev/null; wait "$ip"
  return $r
}
check "a state of another navigation source is refused by the controller" \
  intrude "$work/other-source.yaml" "refused a state of navigation source 2"
check "a second writer of the navigation source is refused while the first is alive" \
  intrude healthy "refused a state from a second writer of navigation source 1"
wait "$launch_pid"; r=$?
check "the bridge stack ran the board, armed by request, on the replayed navigation (launch.sh exit 0)" test "$r" -eq 0
kill -TERM "$board_pid" 2>/dev/null; wait "$board_pid"; board_rc=$?
check "the fake board found every frame it checked well formed (exit 0)" test "$board_rc" -eq 0
check "the board run's checks" /usr/bin/python3 "$here/check_board_run.py" "$work/emu" "$work/board" \
  "$work/board-summary.json" "$repo/bridge/config/t200.yaml"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
