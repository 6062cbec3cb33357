#!/usr/bin/env bash
# A realtime controller facing a plant that dies (kill -9) and is started again: the new plant's
# sequence starts at 1, and the controller must command from its states again. Asserted from the
# data on the ControllerStatus topic (recorded with auv-tap), never from log wording; every wait
# polls that record with a deadline.
#   plant_restart_test.sh BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
bin=$1 repo=$2 domain=$3 work=$4
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
rm -rf "$work"; mkdir -p "$work"
status="$work/tap.log"  # auv-tap echo controller_status: the record
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
start() {  # log name, then the command; sets $last_pid
  local name=$1; shift
  "$@" > "$work/$name.log" 2>&1 &
  last_pid=$!
  pids+=("$last_pid")
}
# ControllerStatus lines after line $1 as "t failsafe", one per line.
statuses_after() {
  tail -n +"$(( $1 + 1 ))" "$status" 2>/dev/null |
    sed -n 's/^ControllerStatus .* t=\([-0-9.]*\) .*[ _]failsafe=\([a-z]*\).*/\1 \2/p'
}
# Polls (every 0.1 s, at most $1 s) until `statuses_after $2 | awk "$3"` prints something; prints it.
wait_for() {
  local limit=$1 from=$2 prog=$3 found i
  for ((i = 0; i < limit * 10; ++i)); do
    found=$(statuses_after "$from" | awk "$prog" | head -n 1)
    [ -n "$found" ] && { echo "$found"; return 0; }
    sleep 0.1
  done
  return 1
}
lines() { wc -l < "$status"; }

"$bin/auv-sim" check --scenario healthy --duration 300 --write "$work/config.yaml" > /dev/null || exit 1
common=(--scenario "$work/config.yaml" --domain "$domain")
start tap "$bin/auv-tap" echo controller_status --domain "$domain" --duration 240
start controller "$bin/auv-controller" "${common[@]}" --mode realtime
controller=$last_pid
start plant1 "$bin/auv-plant" "${common[@]}" --mode realtime --expect-readers 1
plant1=$last_pid

# 1. The first plant is commanded: statuses without the failsafe up to t >= 5 s.
t_kill=$(wait_for 60 0 '$2 == "false" && $1 >= 5 { print $1 }')
check "the controller commands from the first plant's states (up to t = ${t_kill:-?} s)" test -n "$t_kill"

# 2. kill -9: no more states; the watchdog's zero-thrust failsafe engages.
kill -KILL "$plant1"; wait "$plant1" 2>/dev/null
n_kill=$(lines)
check "without states the controller commands zero thrust (failsafe)" wait_for 20 "$n_kill" '$2 == "true" { print $1 }'

# 3. A new plant: its seq and simulated time start over. The controller must command from it again.
n_restart=$(lines)
start plant2 "$bin/auv-plant" "${common[@]}" --mode realtime --expect-readers 1
plant2=$last_pid
first_ok=$(wait_for 60 "$n_restart" '$2 == "false" { print $1 }')
echo "  first status without the failsafe after the restart: t = ${first_ok:-none} (first plant killed at t >= ${t_kill:-?} s)"
check "the failsafe clears on the new plant's states" test -n "$first_ok"
# On the old rule (seq <= last used) a new plant's states were refused until its seq passed the old
# one's, i.e. until its simulated time passed t_kill: the first accepted one came at t >= 5 s.
check "the controller answers the new plant's first seconds (t < 1 s), not only once its seq passes the old one" \
  awk -v t="${first_ok:-1e9}" 'BEGIN { exit !(t < 1.0) }'
check "and keeps commanding from it (t >= 2 s without the failsafe)" \
  wait_for 60 "$n_restart" '$2 == "false" && $1 >= 2 && $1 < 100 { print $1 }'

kill -TERM "$plant2" "$controller"
wait "$controller"; rc=$?
check "the controller stops cleanly on SIGTERM (status 0)" test "$rc" -eq 0
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
