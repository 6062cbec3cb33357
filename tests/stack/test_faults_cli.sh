#!/usr/bin/env bash
# auv-faults and auv-tap end to end, over DDS on loopback.
#   test_faults_cli.sh BIN_DIR REPO_DIR DOMAIN [SCENARIO_DIR]
# BIN_DIR holds auv-faults and auv-tap; REPO_DIR is the source tree (deploy/cyclonedds-loopback.xml, and
# deploy/scenarios unless SCENARIO_DIR is given); DOMAIN is this test's own DDS domain id.
# Every wait is on an event (auv-tap's --count / --wait-for, bounded by --duration), never a fixed sleep.
set -euo pipefail

if [[ $# -lt 3 ]]; then
  echo "usage: $0 BIN_DIR REPO_DIR DOMAIN [SCENARIO_DIR]" >&2
  exit 2
fi
BIN=$1
REPO=$2
DOMAIN=$3
SCENARIOS=${4:-$REPO/deploy/scenarios}
FAULTS=$BIN/auv-faults
TAP=$BIN/auv-tap
PLANT=$BIN/auv-plant
export CYCLONEDDS_URI=file://$REPO/deploy/cyclonedds-loopback.xml
export AUV_SCENARIO_DIR=$SCENARIOS
# Bound on any single command: a hang fails the test instead of blocking ctest until its TIMEOUT.
readonly kCmdTimeout=30
# Background injectors also end by themselves, so nothing outlives the test even if the trap cannot run.
readonly kInjectorLifetime=90

WORK=$(mktemp -d)
PIDS=()
cleanup() {
  local pid
  for pid in "${PIDS[@]}"; do
    kill -TERM "$pid" 2>/dev/null || true
  done
  for pid in "${PIDS[@]}"; do
    wait "$pid" 2>/dev/null || true
  done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

passed=0
failed=0
pass() { echo "PASS: $1"; passed=$((passed + 1)); }
fail() {
  echo "FAIL: $1"
  failed=$((failed + 1))
  if [[ -n ${2:-} && -f $2 ]]; then sed 's/^/    | /' "$2"; fi
}

# run NAME EXPECTED_RC CMD...: runs CMD with stdout/stderr in $WORK/NAME.{out,err}; checks the exit status.
run() {
  local name=$1 want=$2
  shift 2
  local rc=0
  timeout "$kCmdTimeout" "$@" >"$WORK/$name.out" 2>"$WORK/$name.err" || rc=$?
  if [[ $rc -eq $want ]]; then
    return 0
  fi
  echo "    $name: exit $rc, expected $want" >&2
  cat "$WORK/$name.err" >&2
  return 1
}

# Starts an injector in the background; its pid goes into PIDS (for the trap) and LAST_PID. There is no
# plant in most of this test: --allow-no-plant (the plant check has its own section, (g)).
start_injector() {
  local name=$1
  shift
  "$FAULTS" "$@" --allow-no-plant --scan-time 0.3 --domain "$DOMAIN" --exit-after "$kInjectorLifetime" \
    >"$WORK/$name.out" 2>"$WORK/$name.err" &
  LAST_PID=$!
  PIDS+=("$LAST_PID")
}

# Stops an injector with SIGTERM and checks it exits 0 (clean shutdown on a signal).
stop_injector() {
  local name=$1 pid=$2 rc=0
  kill -TERM "$pid"
  wait "$pid" || rc=$?
  # Reaped: forget it, so the trap never signals a pid the system may have reused.
  local kept=() p
  for p in "${PIDS[@]}"; do [[ $p == "$pid" ]] || kept+=("$p"); done
  PIDS=("${kept[@]}")
  if [[ $rc -eq 0 ]]; then pass "$name exits 0 on SIGTERM"; else fail "$name exited $rc on SIGTERM" "$WORK/$name.err"; fi
}

# ---- (a) help -----------------------------------------------------------------------------------
if run help 0 "$FAULTS" --help && grep -q -- "--thruster" "$WORK/help.out"; then
  pass "auv-faults --help exits 0"
else
  fail "auv-faults --help" "$WORK/help.out"
fi
if run tap_help 0 "$TAP" --help && grep -q "echo" "$WORK/tap_help.out"; then
  pass "auv-tap --help exits 0"
else
  fail "auv-tap --help" "$WORK/tap_help.out"
fi

# ---- (b) bad input: exit 2, the problem named, nothing published --------------------------------
# expect_bad NAME NEEDLE ARGS...: exit 2, NEEDLE in stderr, no "published" log line.
expect_bad() {
  local name=$1 needle=$2
  shift 2
  if run "$name" 2 "$FAULTS" "$@" --domain "$DOMAIN" && grep -qF -- "$needle" "$WORK/$name.err" &&
    ! grep -q "published" "$WORK/$name.err"; then
    pass "$name: exit 2 naming '$needle'"
  else
    fail "$name: expected exit 2 and '$needle' in stderr" "$WORK/$name.err"
  fi
}
expect_bad bad_thruster "--thruster" --thruster 9 --effectiveness 0.5
expect_bad bad_effectiveness "--effectiveness" --thruster 3 --effectiveness 1.5
expect_bad two_kinds "give exactly one fault kind" --thruster 3 --dead --bias 2
cat >"$WORK/bad_kind.yaml" <<'EOF'
faults:
  - {thruster: 2, kind: effectiveness, value: 0.5, start_s: 1}
  - {thruster: 4, kind: wobble, value: 0.5, start_s: 3}
EOF
expect_bad bad_timeline_kind "faults[1].kind" --timeline "$WORK/bad_kind.yaml"
expect_bad bad_scenario "no such scenario" --scenario no_such_scenario_here

# A valid mix (scenario + ad hoc appended), validated and printed only.
if run dry_run 0 "$FAULTS" --scenario fault1 --thruster all --intermittent 0.5 --period 2 --at 30 --dry-run &&
  [[ $(grep -c '^event ' "$WORK/dry_run.out") -eq 3 ]] && grep -q '^event 3/3 .*intermittent thruster=all' "$WORK/dry_run.out" &&
  ! grep -q "published" "$WORK/dry_run.err"; then
  pass "--dry-run prints the 3-event timeline, publishes nothing"
else
  fail "--dry-run" "$WORK/dry_run.out"
fi

# ---- (c) publish, then a late joiner receives both events (transient-local) ---------------------
start_injector faults_fault1 --scenario fault1
FAULTS_PID=$LAST_PID
if run echo_fault 0 "$TAP" echo fault --count 2 --duration 10 --domain "$DOMAIN" &&
  [[ $(grep -c '^FaultCommand ' "$WORK/echo_fault.out") -eq 2 ]] &&
  grep -q 'event=1/2 thruster=1 kind=effectiveness value=0.83 start=20 ' "$WORK/echo_fault.out" &&
  grep -q 'event=2/2 thruster=3 kind=effectiveness value=0.83 start=20 ' "$WORK/echo_fault.out" &&
  ! grep -q INVALID "$WORK/echo_fault.out"; then
  pass "auv-tap echo fault receives both fault1 events (thrusters 1 and 3, 0.83 at 20 s)"
else
  fail "auv-tap echo fault" "$WORK/echo_fault.out"
  sed 's/^/    faults| /' "$WORK/faults_fault1.err"
fi

# ---- (d) list shows the fault topic with a writer while auv-faults runs -------------------------
if run list 0 "$TAP" list --wait-for fault --duration 10 --domain "$DOMAIN" &&
  grep -Eq '^auv_FaultCommand +fault +auv_msgs::FaultCommand +[1-9][0-9]* +reliable, transient-local' "$WORK/list.out"; then
  pass "auv-tap list shows auv_FaultCommand with a writer"
else
  fail "auv-tap list" "$WORK/list.out"
fi
stop_injector faults_fault1 "$FAULTS_PID"

# ---- (e) one ad hoc event, silent, published with timeline_size 1 -------------------------------
start_injector faults_adhoc --thruster 2 --stuck 5 --at 3 --for 4 --silent --vehicle-id 7
ADHOC_PID=$LAST_PID
if run echo_adhoc 0 "$TAP" echo fault --count 1 --duration 10 --domain "$DOMAIN" &&
  grep -q '^FaultCommand vid=7 event=1/1 thruster=2 kind=stuck value=5 start=3 ramp=0 duration=4 .*announced=false' \
    "$WORK/echo_adhoc.out"; then
  pass "ad hoc silent stuck fault received"
else
  fail "ad hoc fault" "$WORK/echo_adhoc.out"
fi
stop_injector faults_adhoc "$ADHOC_PID"

# ---- (f) --exit-after ends the injector by itself ------------------------------------------------
if run exit_after 0 "$FAULTS" --scenario fault1 --allow-no-plant --exit-after 0.2 --domain "$DOMAIN"; then
  pass "--exit-after ends with exit 0"
else
  fail "--exit-after" "$WORK/exit_after.err"
fi

# ---- (g) an injector that reaches no plant fails, and publishes nothing ---------------------------
# auv-tap echo is a FaultCommand reader but no plant: it must not count as one.
"$TAP" echo fault --count 1 --duration 20 --domain "$DOMAIN" >"$WORK/echo_none.out" 2>&1 &
TAP_PID=$!
PIDS+=("$TAP_PID")
if run no_plant 1 "$FAULTS" --scenario fault1 --scan-time 0.2 --wait-timeout 2 --domain "$DOMAIN" &&
  grep -q "no plant matched on domain $DOMAIN within 2 s" "$WORK/no_plant.err" && ! grep -q "published" "$WORK/no_plant.err"; then
  pass "no plant within --wait-timeout: exit 1, 'no plant matched', nothing published"
else
  fail "no plant: expected exit 1 and 'no plant matched'" "$WORK/no_plant.err"
fi
kill -TERM "$TAP_PID" 2>/dev/null || true
wait "$TAP_PID" 2>/dev/null || true
if [[ ! -s $WORK/echo_none.out ]] || ! grep -q '^FaultCommand ' "$WORK/echo_none.out"; then
  pass "the refused injection delivered no event to a reader"
else
  fail "the refused injection delivered events" "$WORK/echo_none.out"
fi

# A plant waiting for its peers (lockstep, no controller) is a plant: the injection reaches it.
"$PLANT" --scenario fault1 --mode lockstep --expect-readers 0 --startup-timeout 60 --domain "$DOMAIN" \
  >"$WORK/plant.out" 2>"$WORK/plant.err" &
PLANT_PID=$!
PIDS+=("$PLANT_PID")
if run with_plant 0 "$FAULTS" --thruster 4 --effectiveness 0.5 --at 10 --scan-time 0.2 --wait-timeout 20 \
  --exit-after 0.2 --domain "$DOMAIN"; then
  pass "with a plant on the domain the injector publishes and exits 0"
else
  fail "with a plant: expected exit 0" "$WORK/with_plant.err"
fi
t0=$(date +%s%N)
kill -TERM "$PLANT_PID"
prc=0
wait "$PLANT_PID" || prc=$?
ms=$((($(date +%s%N) - t0) / 1000000))
if [[ $prc -eq 0 && $ms -le 3000 ]]; then
  pass "a plant waiting for peers stops on SIGTERM (exit 0 in $ms ms)"
else
  fail "plant on SIGTERM during its startup wait: exit $prc after $ms ms" "$WORK/plant.err"
fi

# ---- (h) ad hoc ids never overwrite a running timeline by default --------------------------------
start_injector timeline_a --scenario fault1
A_PID=$LAST_PID
if run echo_a 0 "$TAP" echo fault --count 2 --duration 10 --domain "$DOMAIN"; then
  pass "timeline A (fault1, event ids 1 and 2) is up"
else
  fail "timeline A" "$WORK/timeline_a.err"
fi
start_injector adhoc_b --thruster 5 --dead --at 40
B_PID=$LAST_PID
# Three instances must be held: A's 1 and 2 untouched, B's event above them.
if run echo_ab 0 "$TAP" echo fault --count 3 --duration 15 --domain "$DOMAIN" &&
  grep -q '^FaultCommand vid=1 event=1/2 thruster=1 kind=effectiveness' "$WORK/echo_ab.out" &&
  grep -q '^FaultCommand vid=1 event=2/2 thruster=3 kind=effectiveness' "$WORK/echo_ab.out" &&
  grep -q '^FaultCommand vid=1 event=3/1 thruster=5 kind=dead' "$WORK/echo_ab.out"; then
  pass "an ad hoc injector takes event id 3, above the running timeline's 1 and 2"
else
  fail "ad hoc ids: expected events 1/2, 2/2 (thrusters 1, 3) and 3/1 (thruster 5)" "$WORK/echo_ab.out"
  sed 's/^/    adhoc_b| /' "$WORK/adhoc_b.err"
fi
# An explicit --first-event-id still wins, and says what it replaces.
if run explicit_id 0 "$FAULTS" --thruster 6 --dead --first-event-id 2 --allow-no-plant --scan-time 0.5 \
  --exit-after 0.2 --domain "$DOMAIN" &&
  grep -q "event id(s) 2 of vehicle 1 are held by another injector" "$WORK/explicit_id.err" &&
  grep -q "published event_id 2 " "$WORK/explicit_id.err"; then
  pass "--first-event-id 2 publishes id 2 and warns that id 2 is held (by timeline A)"
else
  fail "--first-event-id collision warning" "$WORK/explicit_id.err"
fi
stop_injector adhoc_b "$B_PID"
stop_injector timeline_a "$A_PID"

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
