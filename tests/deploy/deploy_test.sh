#!/usr/bin/env bash
# deploy/launch.sh and README.md's commands as a new user meets them: usage errors, status/stop
# against a reused pid, tools that find a running stack with CYCLONEDDS_URI unset, launch progress,
# and every line of the README's "Using it" block, run as written. Waits on data, never on sleeps.
#   deploy_test.sh CASE BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
case_name=$1 bin=$2 repo=$3 domain=$4 work=$5
launch="$repo/deploy/launch.sh"
rm -rf "$work"; mkdir -p "$work/runtime"
export XDG_RUNTIME_DIR="$work/runtime"  # launch.sh's "last stack started" marker: this test's own
unset CYCLONEDDS_URI AUV_DOMAIN          # what a new user has: nothing set by hand
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}
one_line() { [ "$(wc -l < "$1")" -eq 1 ] || { echo "  got:"; sed 's/^/  | /' "$1"; return 1; }; }
no_stray_status() { ! grep -qE ' [0-9]+$' "$1" || { echo "  ends in a number: $(cat "$1")"; return 1; }; }
progress_lines() { grep -E '^\[launch\] t = [0-9.]+ / [0-9.]+ s simulated, [0-9.]+x real time, alarms: ' "$1"; }
rtfs() { progress_lines "$1" | sed -E 's/.* ([0-9.]+)x real time.*/\1/'; }
wait_for_state() {  # bounded wait until the stack on $domain publishes its state (or the launcher ended)
  "$bin/auv-tap" echo state --count 1 --duration 60 --domain "$domain" > /dev/null
}

case "$case_name" in
  usage)
    # Each usage error: exit 2, one line, no stray " 2" at its end, no process started.
    mkdir -p "$work/held" && : > "$work/held/run.mcap"   # a folder that holds an earlier run is never recorded over
    n=0
    while IFS= read -r args; do
      n=$((n + 1))
      eval "set -- $args"
      "$launch" "$@" --bin "$bin" > "$work/out$n" 2> "$work/err$n"; r=$?
      check "launch.sh $args: exit 2 (got $r)" test "$r" -eq 2
      check "launch.sh $args: one line on stderr" one_line "$work/err$n"
      check "launch.sh $args: no stray status at the end" no_stray_status "$work/err$n"
      check "launch.sh $args: nothing on stdout" test ! -s "$work/out$n"
    done <<EOF
--bogus
--scenario
--out
--mode fast --out $work/a
--domain abc --out $work/a
--domain 999 --out $work/a
--duration nan --out $work/a
--progress 0 --out $work/a
--scenario no-such-scenario --out $work/a
--respawn pilot --out $work/a
--respawn controller --respawn-delay 0 --out $work/a
--respawn controller --respawn-max x --out $work/a
--out $work/held
status --mode lockstep
stop --bogus

EOF
    check "no process was started by a usage error" test ! -e "$work/a/stack.pids"
    for args in "--scenario" "--bogus"; do  # main-job.sh refuses these before it builds anything
      "$repo/deploy/main-job.sh" $args > /dev/null 2> "$work/mj.err"; r=$?
      check "main-job.sh $args: exit 2 (got $r)" test "$r" -eq 2
      check "main-job.sh $args: one line on stderr" one_line "$work/mj.err"
    done
    check "launch.sh --help exits 0" "$launch" --help > "$work/help"
    check "--help shows the commands and options" grep -q -- "--progress S" "$work/help"
    check "--help names status and stop" grep -q "launch.sh stop" "$work/help"
    check "launch.sh status --help exits 0" "$launch" status --help > /dev/null
    ;;
  pid_reuse)
    # stack.pids naming unrelated live processes (pids since reused): a `sleep` recorded under the
    # wrong start time must be reported as not ours and survive `stop`; one recorded right is ours.
    sleep 300 & stranger=$!
    sleep 300 & genuine=$!
    start_of() { local s; s=$(cat "/proc/$1/stat"); s=${s##*) }; set -- $s; echo "${20}"; }
    mkdir -p "$work/stack"
    { echo "launch $stranger 1"; echo "plant $stranger 1"; echo "controller $genuine $(start_of $genuine)"; } \
      > "$work/stack/stack.pids"
    "$launch" status --out "$work/stack" > "$work/status.txt"; r=$?
    cat "$work/status.txt"
    check "status reports the reused pid as not ours" grep -qx "plant $stranger not running (pid reused)" "$work/status.txt"
    check "status reports the launcher's reused pid as not ours" grep -qx "launch $stranger not running (pid reused)" "$work/status.txt"
    check "status reports the genuine process as running" grep -qx "controller $genuine running" "$work/status.txt"
    check "status exits 0 while a genuine process runs" test "$r" -eq 0
    "$launch" stop --out "$work/stack" 2> "$work/stop.txt"; r=$?
    cat "$work/stop.txt"
    check "stop exits 0" test "$r" -eq 0
    check "the unrelated process survived stop" kill -0 "$stranger"
    for _ in $(seq 1 50); do kill -0 "$genuine" 2>/dev/null || break; sleep 0.1; done
    check "the genuine process was stopped" bash -c "! kill -0 $genuine 2>/dev/null"
    check "stop said it left the reused pid alone" grep -q "plant $stranger: not running (pid reused): not signalled" "$work/stop.txt"
    "$launch" status --out "$work/stack" > /dev/null; r=$?
    check "status then exits 1: nothing of ours runs" test "$r" -eq 1
    # A stack.pids of an older launcher (no start times) cannot be verified: never signalled.
    echo "plant $stranger" > "$work/stack/stack.pids"
    "$launch" stop --out "$work/stack" 2> /dev/null
    check "an entry without a start time is never signalled" kill -0 "$stranger"
    kill "$stranger" 2>/dev/null; wait 2>/dev/null
    ;;
  tools_find_stack)
    # A realtime stack started by launch.sh; the tools, with CYCLONEDDS_URI unset, must see it.
    "$launch" --csv-topics --scenario healthy --mode realtime --duration 60 --out "$work/stack" --domain "$domain" --bin "$bin" \
      --progress 2 > "$work/launch.out" 2> "$work/launch.err" &
    lp=$!
    check "auv-tap echo state --count 1 sees the stack (CYCLONEDDS_URI unset)" \
      "$bin/auv-tap" echo state --count 1 --duration 60 --domain "$domain"
    "$bin/auv-tap" list --domain "$domain" > "$work/list.txt"; r=$?
    cat "$work/list.txt"
    check "auv-tap list exits 0" test "$r" -eq 0
    check "auv-tap list sees the plant's state writer" grep -qE '^auv_VehicleState .* 1 ' "$work/list.txt"
    check "auv-tap list sees the controller's command writer" grep -qE '^auv_ThrusterCommand .* 1 ' "$work/list.txt"
    # An ad hoc fault reaches the plant: the monitor records it in topics/fault_command.csv.
    check "auv-faults finds the stack's readers" "$bin/auv-faults" --thruster 3 --effectiveness 0.5 --at 1000 \
      --wait-readers 2 --wait-timeout 20 --exit-after 1 --domain "$domain"
    # Progress: at least three reports, whose simulated time grows at about real time.
    for _ in $(seq 1 100); do [ "$(progress_lines "$work/launch.err" | wc -l)" -ge 3 ] && break; sleep 0.2; done
    check "launch.sh stop stops it" "$launch" stop --out "$work/stack"
    wait "$lp"; r=$?
    cat "$work/launch.err"
    check "the launcher reports an interrupted run (130)" test "$r" -eq 130
    check "the recorded fault timeline holds the ad hoc event (thruster 3 at 0.5)" \
      /usr/bin/python3 -c "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if x['vehicle_id'] == '1' and x['thruster'] == '3' and x['kind'] == 'effectiveness' and float(x['value']) == 0.5 and float(x['start_s']) == 1000]; sys.exit(0 if r else 1)" \
      "$work/stack/topics/fault_command.csv"
    check "launch.sh printed >= 3 progress reports" test "$(progress_lines "$work/launch.err" | wc -l)" -ge 3
    check "the last realtime report's factor is about 1 (0.5-1.5)" \
      awk -v f="$(rtfs "$work/launch.err" | tail -n 1)" 'BEGIN { exit !(f >= 0.5 && f <= 1.5) }'
    progress_lines "$work/launch.err" | sed -E 's/.* t = ([0-9.]+) .*/\1/' > "$work/times.txt"
    check "the reports' simulated time grows" sort -c -g "$work/times.txt"
    check "it printed where the logs are" grep -qF "logs: $work/stack/logs/" "$work/launch.err"
    check "it printed the run folder" grep -qx "run folder: $work/stack" "$work/launch.out"
    ;;
  lockstep_progress)
    # A 600 s lockstep run takes several seconds: progress must show it, faster than real time.
    check "launch.sh runs fault2 600 s in lockstep" "$launch" --csv-topics --scenario fault2 --mode lockstep --duration 600 \
      --out "$work/stack" --domain "$domain" --bin "$bin" --progress 1 > "$work/launch.out" 2> "$work/launch.err"
    cat "$work/launch.err"
    check "launch.sh printed progress reports" test "$(progress_lines "$work/launch.err" | wc -l)" -ge 1
    check "a lockstep report runs faster than real time (> 2x)" \
      awk -v f="$(rtfs "$work/launch.err" | sort -g | tail -n 1)" 'BEGIN { exit !(f > 2) }'
    check "it printed where the logs are" grep -qF "logs: $work/stack/logs/" "$work/launch.err"
    check "launch.sh --quiet runs fault1 in lockstep" "$launch" --csv-topics --scenario fault1 --mode lockstep --duration 30 \
      --out "$work/quiet" --domain "$domain" --bin "$bin" --quiet > "$work/quiet.out" 2> "$work/quiet.err"
    check "--quiet prints nothing on stderr" test ! -s "$work/quiet.err"
    check "--quiet still prints the run folder" grep -qx "run folder: $work/quiet" "$work/quiet.out"
    # An edit of launch.sh under a running stack (a git pull) changes nothing the running launcher does: a copy
    # is overwritten with "exit 7" lines once its stack is up (bash reading on would hit one and exit 7).
    mkdir -p "$work/edit/deploy"
    cp "$launch" "$work/edit/deploy/launch.sh"
    ln -s "$repo/deploy/cyclonedds-loopback.xml" "$repo/deploy/security" "$work/edit/deploy/"
    "$work/edit/deploy/launch.sh" --scenario fault1 --mode lockstep --out "$work/edited" --domain "$domain" \
      --bin "$bin" > "$work/edited.out" 2> "$work/edited.err" &
    lp=$!
    wait_for_state
    yes "exit 7" | head -n "$(wc -c < "$launch")" > "$work/edit/deploy/launch.sh"
    wait "$lp"; r=$?
    check "a launcher whose script was overwritten under it still ends its run and exits 0 (got $r)" test "$r" -eq 0
    check "... having written the run folder" grep -qx "run folder: $work/edited" "$work/edited.out"
    check "... and its metrics" test -s "$work/edited/metrics.json"
    ;;
  readme)
    # Every command of README.md's "Using it" block, in order, in a scratch copy of the layout
    # (deploy/ and build/ as in the repository, runs/ fresh). `--domain N` becomes this test's.
    scratch="$work/scratch"
    mkdir -p "$scratch"
    ln -s "$repo/deploy" "$scratch/deploy"
    ln -s "$(cd "$bin/.." && pwd)" "$scratch/build"
    export AUV_DOMAIN=$domain  # lines without --domain stay off other tests' domains
    awk '/^## Using it/ { s = 1; next } s && /^```sh/ { b = 1; next } b && /^```/ { exit } b' "$repo/README.md" \
      > "$work/lines.txt"
    check "README.md has a 'Using it' block of commands" test "$(grep -c . "$work/lines.txt")" -ge 5
    first_failed="" bg="" n=0
    while IFS= read -r line; do
      n=$((n + 1))
      [[ "$line" =~ ^[[:space:]]*(#|$) ]] && continue
      cmd=$(sed -E "s/--domain +[^ ]+/--domain $domain/g" <<< "$line")
      code=$(sed -E 's/[[:space:]]+#.*$//' <<< "$cmd")
      echo "---- line $n: $cmd"
      if [[ "$code" =~ \&[[:space:]]*$ ]]; then
        (cd "$scratch" && exec bash -c "${code%&*}") > "$work/bg.log" 2>&1 &
        bg=$!
        wait_for_state; r=$?
        kill -0 "$bg" 2>/dev/null || { wait "$bg"; r=$?; bg=""; }
        bg_line="line $n: $line"
      else
        (cd "$scratch" && timeout 120 bash -c "$cmd") < /dev/null; r=$?
      fi
      check "README line $n runs as written: $line" test "$r" -eq 0
      [ "$r" -eq 0 ] || [ -n "$first_failed" ] || first_failed="line $n: $line (status $r)"
    done < "$work/lines.txt"
    if [ -n "$bg" ]; then
      kill -0 "$bg" 2>/dev/null && (cd "$scratch" && deploy/launch.sh stop) # the block forgot to stop it
      wait "$bg"; r=$?
      cat "$work/bg.log"
      check "the background line ended well or was stopped (0 or 130, got $r): $bg_line" \
        bash -c "[ $r -eq 0 ] || [ $r -eq 130 ]"
      [ "$r" -eq 0 ] || [ "$r" -eq 130 ] || [ -n "$first_failed" ] || first_failed="$bg_line (status $r)"
    fi
    [ -z "$first_failed" ] || echo "first README line that fails: $first_failed"
    ;;
  *) echo "unknown case $case_name"; exit 2 ;;
esac
finish
