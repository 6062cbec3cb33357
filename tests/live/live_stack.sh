#!/usr/bin/env bash
# auv-live in front of real stack runs (ctest live_stack, label live; live_dashboard_stack, label
# browser). auv-live starts first and stays up while two stacks run one after the other on its
# domain, a lockstep one and then a realtime one; a viewer connects before the first:
#   client  — the reference Foxglove client (stack_client.mjs): every channel of the recording
#             advertised and schema-valid, a fault requested mid-run that the plant applies, and
#             the second (realtime) run followed after the first stopped;
#   browser — headless Chromium on the built-in dashboard (browser/dashboard_check.mjs): the
#             path and thrusters update, a fault button is clicked and confirmed, the screenshot
#             is kept in the run folder.
# Either way the fault must reach the plant: the first run's recording holds the injected event
# and the plant's ThrusterStatus shows the thruster dead.
#   secure  — the client case under DDS Security (ctest live_secured, label security): credentials
#             from deploy/security/make-credentials.sh, both stacks and auv-live secured (auv-live
#             as its own `live` identity, which may publish FaultCommand and read every topic), a
#             shorter first run. Waits on files, logs and process exits,
# never on a fixed sleep.
#   live_stack.sh BIN_DIR WORK_DIR DOMAIN client|browser|secure
# Exit 0 passed, 1 failed, 77 skipped (no node/npm; browser: no Chromium).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
[ $# -eq 4 ] || { echo "usage: live_stack.sh BIN_DIR WORK_DIR DOMAIN client|browser|secure" >&2; exit 2; }
bin=$1 work=$2 domain=$3 viewer=$4
client=0; [ "$viewer" = browser ] || client=1   # the reference client is the viewer (client, secure)
launch="$repo/deploy/launch.sh"
command -v node > /dev/null && command -v npm > /dev/null || { echo "SKIP: node/npm not found"; exit 77; }
if [ "$viewer" = browser ]; then
  [ -x /usr/lib/chromium/chromium ] || { echo "SKIP: /usr/lib/chromium/chromium not found (apt-get install chromium)"; exit 77; }
fi
rm -rf "$work/run1" "$work/run2" "$work/export" && mkdir -p "$work"
passed=0 failed=0
check() { local what=$1; shift; if "$@"; then echo "ok: $what"; passed=$((passed + 1)); else echo "FAIL: $what"; failed=$((failed + 1)); fi; }
. "$here/processes.sh"

if [ "$client" -eq 1 ]; then
  "$here/peer/install.sh" "$work/peer" > "$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }
  modules="$work/peer/node_modules"
else
  "$here/browser/install.sh" "$work/browser" > "$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }
  modules="$work/browser/node_modules"
fi

secure=()
if [ "$viewer" = secure ]; then
  rm -rf "$work/creds"
  check "credentials for a secured stack" "$repo/deploy/security/make-credentials.sh" --vehicle-id 1 --out "$work/creds"
  secure=(--secure "$work/creds")
fi

rm -f "$work/port"
"$bin/auv-live" --domain "$domain" --scenario healthy --port 0 --port-file "$work/port" "${secure[@]}" > "$work/live.log" 2>&1 &
live=$!; pids+=("$live")
check "auv-live serves (port file)" wait_file "$work/port" "$live" 30
port=$(cat "$work/port")

# The first run is long enough in lockstep for the viewer to act during it.
run1_s=2000 run2_s=8
[ "$viewer" = browser ] && run1_s=4000
[ "$viewer" = secure ] && run1_s=300   # secured lockstep is slower; 300 s leaves the viewer time to act
if [ "$client" -eq 1 ]; then
  rm -f "$work/ready"
  node "$here/stack_client.mjs" "$modules" "$port" "$work/client.json" --fault dead --fault-after 30 --runs 2 \
    --ready "$work/ready" --timeout 400 > "$work/client.log" 2>&1 &
  viewer_pid=$!; pids+=("$viewer_pid")
  check "the client subscribed to every channel before the stack started" wait_file "$work/ready" "$viewer_pid" 30
fi
"$launch" --scenario healthy --mode lockstep --duration "$run1_s" --out "$work/run1" --domain "$domain" --bin "$bin" "${secure[@]}" \
  --quiet --csv-topics &
stack1=$!; pids+=("$stack1")
if [ "$viewer" = browser ]; then
  NODE_PATH="$modules" node "$here/browser/dashboard_check.mjs" --url "http://127.0.0.1:$port/" \
    --screenshot "$work/run1/dashboard.png" --fault dead --timeout 180 > "$work/browser.json" 2> "$work/browser.log"
  check "the dashboard showed the run, and a confirmed fault button got the server's answer" test $? -eq 0
  cat "$work/browser.json"
  check "the screenshot is kept in the run folder" test -s "$work/run1/dashboard.png"
fi
wait "$stack1"; r=$?
check "the first stack ran its lockstep run beside the viewer (launch.sh exit $r)" test "$r" -eq 0
# The second run is realtime: followed as it happens (the client waits for 100 of its states).
"$launch" --scenario healthy --mode realtime --duration "$run2_s" --out "$work/run2" --domain "$domain" --bin "$bin" --quiet "${secure[@]}"
check "a second stack ran, in real time, after the first stopped, auv-live still up" test $? -eq 0
check "auv-live survived both runs" kill -0 "$live"
if [ "$client" -eq 1 ]; then
  wait "$viewer_pid"; r=$?
  cat "$work/client.log"
  check "the reference client saw both runs, every payload schema-valid, the fault answered and applied (exit $r)" test "$r" -eq 0
fi

# The fault reached the plant: recorded in the first run, and thruster 6 reported dead after it.
check "the first run's recording exports" "$bin/auv-tap" export "$work/run1/run.mcap" --csv "$work/export"
check "the recording holds the viewer's dead-thruster event" test "$(dead_events "$work/export/fault_command.csv")" -ge 1
check "the plant applied it: T6's effectiveness went to 0 ($(dead_states "$work/export/thruster_status.csv") states)" \
  test "$(dead_states "$work/export/thruster_status.csv")" -ge 10
check "auv-live logged the injection" grep -q "fault dead injected" "$work/live.log"
[ "$viewer" = secure ] &&
  check "auv-live ran secured, as its own identity" grep -q "DDS Security: identity 'live'" "$work/live.log"
if [ "$viewer" = client ]; then
  # The stack's recording read by the independent @mcap reader: every sample the plant published.
  published=$(sed -n 's/.*plant done at .* steps, \([0-9]*\) states,.*/\1/p' "$work/run1/logs/plant.log")
  if "$repo/tests/record/peer/install.sh" "$work/mcap" > "$work/mcap-install.log" 2>&1 &&
     MCAP_PEER_DIR="$work/mcap" node --single-threaded "$repo/tests/record/peer/read_mcap.mjs" "$work/run1/run.mcap" > "$work/peer.json"; then
    check "@mcap/core reads the stack's run.mcap: $published states published, all recorded, fields equal the export's" \
      python3 "$repo/tests/record/check_run_peer.py" "$work/peer.json" "$work/export" --published "$published"
  else
    cat "$work/mcap-install.log"
    check "@mcap/core reads the stack's run.mcap indexed" false
  fi
fi
kill -TERM "$live"; wait "$live"; r=$?
check "auv-live stops cleanly on SIGTERM (exit $r)" test "$r" -eq 0
grep "stopped:" "$work/live.log"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
