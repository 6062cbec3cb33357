#!/usr/bin/env bash
# A realtime controller and plant, then the hardware bridge (mock device), with stack.realtime fifo
# (SCHED_FIFO 80, dds_receive): each process steps on a SCHED_FIFO thread and receives on Cyclone's
# one "recv" thread at SCHED_FIFO 80 (no "recvUC"), read from /proc while they run, and the loop
# still answers its states (the controller's --timing-out figures). Without the permission for SCHED_FIFO the scheduling checks are skipped and
# the loop must run all the same. Waits poll with deadlines.
#   realtime_fifo_test.sh BIN_DIR DOMAIN WORK_DIR
set -uo pipefail
bin=$1 domain=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/../support/checks.sh"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

cat > "$work/fifo.yaml" <<YAML
scenario: healthy-fifo
duration_s: 8
faults: []
stack:
  realtime: {policy: fifo, priority: 80}
YAML
"$bin/auv-sim" check --scenario "$work/fifo.yaml" --write "$work/config.yaml" > /dev/null || exit 1
common=(--scenario "$work/config.yaml" --domain "$domain" --mode realtime)

# The scheduling of PID's threads named NAME ("main": the thread PID itself), one per line: "1 80" is
# SCHED_FIFO 80 (stat fields 41 and 40).
policies() {
  local pid=$1 name=$2 t
  for t in /proc/"$pid"/task/*; do
    if [ "$name" = main ]; then [ "${t##*/}" = "$pid" ] || continue
    else [ "$(cat "$t/comm" 2>/dev/null)" = "$name" ] || continue; fi
    sed 's/^.*) //' "$t/stat" | awk '{ print $39, $38 }'
  done
}
# Polls (every 0.1 s, at most 20 s) until PID's thread NAME runs "1 80"; prints what it saw last.
wait_fifo() {
  local pid=$1 name=$2 seen i
  for ((i = 0; i < 200; ++i)); do
    seen=$(policies "$pid" "$name")
    [ "$seen" = "1 80" ] && { echo "$seen"; return 0; }
    sleep 0.1
  done
  echo "${seen:-none}"
  return 1
}

"$bin/auv-controller" "${common[@]}" --timing-out "$work/timing.json" > "$work/controller.log" 2>&1 &
controller=$!
pids+=("$controller")
"$bin/auv-plant" "${common[@]}" --expect-readers 1 > "$work/plant.log" 2>&1 &
plant=$!
pids+=("$plant")

# Granted? A throw-away SCHED_FIFO 80 process says so (chrt, util-linux).
granted=0
chrt -f 80 true 2> /dev/null && granted=1
# The scheduling checks of PROCESS (a variable holding its pid).
check_fifo() {
  local p=$1 pid=${!1} seen main
  seen=$(wait_fifo "$pid" recv)
  check "the $p receives on one SCHED_FIFO 80 thread (recv: $seen)" test "$seen" = "1 80"
  check "the $p starts no recvUC thread" test -z "$(policies "$pid" recvUC)"
  main=$(wait_fifo "$pid" main)
  check "the $p's main thread runs SCHED_FIFO 80 ($main)" test "$main" = "1 80"
}
if [ "$granted" = 1 ]; then
  for p in controller plant; do check_fifo "$p"; done
else
  echo "SKIP SCHED_FIFO is not permitted here: the scheduling checks"
fi

wait "$plant"; plant_rc=$?
check "the plant ran its 8 s (exit $plant_rc)" test "$plant_rc" = 0
kill -INT "$controller"; wait "$controller"; controller_rc=$?
check "the controller stopped cleanly (exit $controller_rc)" test "$controller_rc" = 0
answered=$(python3 -c 'import json, sys; t = json.load(open(sys.argv[1])); print(t["states_seen"], t["states_answered"])' \
  "$work/timing.json" 2>/dev/null)
echo "states seen, answered: ${answered:-none}"
check "the controller answered most of the plant's 800 states" \
  awk -v a="${answered:-0 0}" 'BEGIN { split(a, x, " "); exit !(x[1] >= 700 && x[2] >= 0.9 * x[1]) }'

# The bridge in the plant's place, its mock device behind it: the same scheduling.
"$bin/auv-bridge" run --bridge-config "$here/../../bridge/config/mock.yaml" --scenario "$work/config.yaml" \
  --domain "$domain" --expect-readers 0 --duration 4 > "$work/bridge.log" 2>&1 &
bridge=$!
pids+=("$bridge")
[ "$granted" = 1 ] && check_fifo bridge
wait "$bridge"; bridge_rc=$?
check "the bridge ran its 4 s (exit $bridge_rc)" test "$bridge_rc" = 0

# Lockstep with the same configuration: stack.realtime is for realtime loops only. A lockstep controller at
# SCHED_FIFO would yield-poll ahead of the plant that shares its CPU (stack.lockstep_cpu), so after a whole
# lockstep run (the plant's end) its main thread still runs normal ("0 0": SCHED_OTHER, priority 0).
lockstep=(--scenario "$work/config.yaml" --domain "$domain" --mode lockstep)
"$bin/auv-controller" "${lockstep[@]}" > "$work/lockstep_controller.log" 2>&1 &
lcontroller=$!
pids+=("$lcontroller")
"$bin/auv-plant" "${lockstep[@]}" --duration 2 --expect-readers 1 > "$work/lockstep_plant.log" 2>&1
lplant_rc=$?
check "the lockstep plant ran its 2 s (exit $lplant_rc)" test "$lplant_rc" = 0
lmain=$(policies "$lcontroller" main)
check "the lockstep controller's main thread runs SCHED_OTHER after the run (${lmain:-none})" test "$lmain" = "0 0"
kill -INT "$lcontroller"; wait "$lcontroller"; lcontroller_rc=$?
check "the lockstep controller stopped cleanly (exit $lcontroller_rc)" test "$lcontroller_rc" = 0

checks_summary
