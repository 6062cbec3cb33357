#!/usr/bin/env bash
# A monitor killed with SIGKILL mid-run leaves its topics files complete (whole lines, every column);
# a second monitor on the same run folder records segment-2 beside them, leaves them byte for byte
# as they were, and learns the faults injected before it started (transient-local FaultCommand).
# A realtime fault1 stack started by hand (as tests/stack's plant_sigterm case), waiting on files
# and processes, never on fixed sleeps.
#   monitor_restart.sh BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
bin=$1 repo=$2 domain=$3 work=$4
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
rm -rf "$work"; mkdir -p "$work/run/logs"
run=$work/run
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}
wait_lines() {  # file n pid: bounded wait (30 s) until file has >= n lines, while pid runs
  local end=$((SECONDS + 30))
  while [ $SECONDS -lt $end ]; do
    [ "$(wc -l < "$1" 2>/dev/null || echo 0)" -ge "$2" ] && return 0
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}
wait_log() {  # file pattern pid: bounded wait (30 s) until pattern is in file, while pid runs
  local end=$((SECONDS + 30))
  while [ $SECONDS -lt $end ]; do
    grep -q "$2" "$1" 2>/dev/null && return 0
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}
topics_complete() {  # dir: every topics file ends with a newline and each row has the header's columns
  /usr/bin/python3 - "$1" <<'EOF'
import csv, glob, os, sys
files = sorted(glob.glob(os.path.join(sys.argv[1], "*.csv")))
ok = len(files) == 6
for f in files:
    data = open(f).read()
    rows = list(csv.reader(data.splitlines()))
    bad = [i for i, r in enumerate(rows) if len(r) != len(rows[0])]
    print(f"  {os.path.basename(f)}: {len(rows) - 1} rows{', ragged rows ' + str(bad[:3]) if bad else ''}")
    ok = ok and data.endswith("\n") and len(rows) >= 2 and not bad
sys.exit(0 if ok else 1)
EOF
}

"$bin/auv-sim" check --scenario fault1 --duration 12 --write "$work/config.yaml" > /dev/null
common=(--scenario "$work/config.yaml" --domain "$domain")
"$bin/auv-monitor" "${common[@]}" --csv-topics --mode realtime --out "$run" > "$run/logs/monitor.log" 2>&1 & m1=$!
"$bin/auv-faults" "${common[@]}" > "$run/logs/faults.log" 2>&1 & fp=$!
"$bin/auv-controller" "${common[@]}" --mode realtime > "$run/logs/controller.log" 2>&1 & cp=$!
"$bin/auv-plant" "${common[@]}" --mode realtime --expect-readers 2 --expect-faults > "$run/logs/plant.log" 2>&1 & pp=$!
pids=("$m1" "$fp" "$cp" "$pp")

# 1. The first monitor streams: one second of states and both fault events on disk while it runs.
check "the running monitor has streamed 1 s of states" wait_lines "$run/topics/vehicle_state.csv" 101 "$m1"
check "the running monitor has streamed both fault events" wait_lines "$run/topics/fault_command.csv" 3 "$m1"
kill -KILL "$m1"; wait "$m1" 2>/dev/null
check "a SIGKILLed monitor leaves every topics file complete" topics_complete "$run/topics"
cp -a "$run/topics" "$work/topics-at-kill"
# Its run.mcap was never closed: reported as damaged (exit 4), and it holds every sample the CSVs
# had at the kill (both are written by the same flush, the recording first).
"$bin/auv-tap" export "$run/run.mcap" --csv "$work/mcap-at-kill" 2> "$work/mcap-at-kill.err"; r=$?
check "the killed monitor's run.mcap is reported damaged, not whole (exit $r)" test "$r" -eq 4
check "it says the footer is missing" grep -q "no footer" "$work/mcap-at-kill.err"
for f in vehicle_state fault_command; do
  check "the killed monitor's run.mcap holds every $f row its CSV had" \
    cmp "$work/topics-at-kill/$f.csv" <(head -n "$(wc -l < "$work/topics-at-kill/$f.csv")" "$work/mcap-at-kill/$f.csv")
done

# 2. A second monitor on the same folder: segment 2, the first one left as it was.
"$bin/auv-monitor" "${common[@]}" --csv-topics --mode realtime --out "$run" > "$run/logs/monitor-2.log" 2>&1 & m2=$!
pids+=("$m2")
check "the second monitor says it records segment 2, and why" \
  wait_log "$run/logs/monitor-2.log" "already holds an earlier monitor's recording.*segment 2 into $run/segment-2" "$m2"
check "the second monitor streams into segment-2/topics" wait_lines "$run/segment-2/topics/vehicle_state.csv" 101 "$m2"
check "the plant runs to its end (12 s)" wait "$pp"
kill -TERM "$m2"; wait "$m2"; r=$?
check "the second monitor ends well (status $r)" test "$r" -eq 0
kill -TERM "$cp" "$fp" 2>/dev/null; wait "$cp" "$fp" 2>/dev/null

for f in config.yaml timeseries.csv metrics.json; do
  check "segment-2 has $f" test -s "$run/segment-2/$f"
done
check "segment-2's topics are complete" topics_complete "$run/segment-2/topics"
check "the first segment's topics are byte for byte as the kill left them" diff -r "$work/topics-at-kill" "$run/topics"
check "segment-2's run.mcap is complete" "$bin/auv-tap" info "$run/segment-2/run.mcap"
check "no other file was written into the first segment" \
  bash -c "! ls '$run' | grep -qE '^(config.yaml|timeseries.csv|metrics.json)$'"
check "the first segment's run.mcap is as the kill left it" cmp <(cd "$work/mcap-at-kill" && cat ./*.csv) \
  <("$bin/auv-tap" export "$run/run.mcap" --csv "$work/mcap-later" 2>/dev/null; cd "$work/mcap-later" && cat ./*.csv)
check "segment-2's config.yaml holds the faults injected before it started" /usr/bin/python3 -c \
  "import sys,yaml; a=yaml.safe_load(open(sys.argv[1]))['faults']; b=yaml.safe_load(open(sys.argv[2]))['faults']; print('  faults', a); sys.exit(0 if a == b and len(a) == 2 else 1)" \
  "$run/segment-2/config.yaml" "$work/config.yaml"
check "segment-2's metrics know the fault onset (20 s)" /usr/bin/python3 -c \
  "import json,sys; m=json.load(open(sys.argv[1])); print('  fault_onset_s', m['fault_onset_s']); sys.exit(0 if m['fault_onset_s'] == 20 else 1)" \
  "$run/segment-2/metrics.json"
check "segment-2's rows start after the first segment's last state" /usr/bin/python3 -c \
  "import csv,sys; a=[float(r['t']) for r in csv.DictReader(open(sys.argv[1]))]; b=[float(r['t']) for r in csv.DictReader(open(sys.argv[2]))]; print('  segment 1 states to', a[-1], 's; segment 2 rows from', b[0], 'to', b[-1], 's'); sys.exit(0 if b and b[0] > a[-1] else 1)" \
  "$run/topics/vehicle_state.csv" "$run/segment-2/timeseries.csv"
finish
