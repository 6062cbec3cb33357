#!/usr/bin/env bash
# auv-live for one vehicle of a fleet (ctest live_fleet, label live;fleet): two vehicles in real time
# (deploy/launch.sh --vehicles 2, each in its own DDS partition) and auv-live configured as vehicle 2
# (stack.vehicle_id 2, stack.own_partition). The reference Foxglove client (stack_client.mjs
# --vehicle 2) must see vehicle 2's samples only and requests a dead thruster mid-run. Then:
#   - the fault reached vehicle 2's plant and recording, and not vehicle 1's;
#   - auv-live's readers matched vehicle 2's writers only (each plant's count of state readers);
# Waits on files and process exits, never on a fixed sleep.
#   live_fleet.sh BIN_DIR WORK_DIR DOMAIN
# Exit 0 passed, 1 failed, 77 skipped (no node/npm).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
[ $# -eq 3 ] || { echo "usage: live_fleet.sh BIN_DIR WORK_DIR DOMAIN" >&2; exit 2; }
bin=$1 work=$2 domain=$3
command -v node > /dev/null && command -v npm > /dev/null || { echo "SKIP: node/npm not found"; exit 77; }
rm -rf "$work/run" "$work/export-1" "$work/export-2" && mkdir -p "$work/runtime"
export XDG_RUNTIME_DIR="$work/runtime"   # launch.sh's "last stack started" marker: this test's own
unset AUV_DOMAIN
. "$repo/tests/support/checks.sh"
. "$here/processes.sh"

"$here/peer/install.sh" "$work/peer" > "$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }
# auv-live as vehicle 2 of the fleet: the configuration launch.sh gives vehicle 2 (its id, its partition).
printf 'scenario: healthy\nstack: {vehicle_id: 2, own_partition: true}\n' > "$work/live-vehicle-2.yaml"
rm -f "$work/port" "$work/ready"
"$bin/auv-live" --domain "$domain" --scenario "$work/live-vehicle-2.yaml" --mode realtime --port 0 \
  --port-file "$work/port" > "$work/live.log" 2>&1 &
live=$!; pids+=("$live")
check "auv-live serves (port file)" wait_file "$work/port" "$live" 30
node "$here/stack_client.mjs" "$work/peer/node_modules" "$(cat "$work/port")" "$work/client.json" \
  --vehicle 2 --fault dead --fault-after 3 --runs 1 --ready "$work/ready" --timeout 120 > "$work/client.log" 2>&1 &
viewer=$!; pids+=("$viewer")
check "the client subscribed to every channel before the fleet started" wait_file "$work/ready" "$viewer" 30
"$repo/deploy/launch.sh" --vehicles 2 --scenario healthy --mode realtime --duration 12 --domain "$domain" \
  --bin "$bin" --quiet --out "$work/run" > "$work/launch.log" 2>&1
r=$?
check "launch.sh --vehicles 2 ran (exit $r)" test "$r" -eq 0
[ "$r" -eq 0 ] || sed 's/^/  | /' "$work/launch.log"
wait "$viewer"; r=$?
cat "$work/client.log"
check "the reference client saw the run, every payload schema-valid, the fault answered and applied (exit $r)" \
  test "$r" -eq 0
check "every message the client got named vehicle 2" \
  python3 -c 'import json, sys; v = json.load(open(sys.argv[1]))["vehicles"]; print("  vehicles:", v)
sys.exit(v != [2])' "$work/client.json"

for k in 1 2; do
  check "vehicle $k's recording exports" "$bin/auv-tap" export "$work/run/vehicle-$k/run.mcap" --csv "$work/export-$k"
done
check "vehicle 2's recording holds the viewer's dead-thruster event" \
  test "$(dead_events "$work/export-2/fault_command.csv")" -ge 1
check "vehicle 2's plant applied it ($(dead_states "$work/export-2/thruster_status.csv") states with T6 dead)" \
  test "$(dead_states "$work/export-2/thruster_status.csv")" -ge 10
check "vehicle 1's recording holds no such event" test "$(dead_events "$work/export-1/fault_command.csv")" -eq 0
check "vehicle 1's plant never had T6 dead" test "$(dead_states "$work/export-1/thruster_status.csv")" -eq 0
# auv-live reads in vehicle-2 only: vehicle 2's state writer matched its controller, the monitor and
# auv-live; vehicle 1's only its controller and the monitor.
for k in 1 2; do
  want=2; [ "$k" -eq 2 ] && want=3
  got=$(sed -nE 's/.* ([0-9]+) state reader\(s\) and [0-9]+ command writer\(s\) matched over the run.*/\1/p' \
    "$work/run/vehicle-$k/logs/plant.log")
  check "vehicle $k's state writer matched $want readers (got ${got:-none})" test "${got:-x}" = "$want"
done
kill -TERM "$live"; wait "$live"; r=$?
check "auv-live stops cleanly on SIGTERM (exit $r)" test "$r" -eq 0
checks_summary
