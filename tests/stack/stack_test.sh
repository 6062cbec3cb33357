#!/usr/bin/env bash
# Multi-process tests of the stack through deploy/launch.sh. Each case uses its own DDS domain and
# waits on the processes (the plant ends the run at the scenario's simulated end), never on sleeps.
#   stack_test.sh CASE BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
case_name=$1 bin=$2 repo=$3 domain=$4 work=$5
launch="$repo/deploy/launch.sh"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
rm -rf "$work"; mkdir -p "$work"
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
no_process_left() {  # every pid the launcher recorded is gone
  local f=$1/stack.pids
  [ -f "$f" ] || return 0
  while read -r name pid _; do
    if kill -0 "$pid" 2>/dev/null; then echo "  $name (pid $pid) is still running"; return 1; fi
  done < "$f"
}
json() {  # file key: prints the value (python, for nulls and lists)
  /usr/bin/python3 -c "import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; print('null' if v is None else v)" "$1" "$2"
}
csv_max_at_least() {  # file column min label: the column's largest whole number is >= min
  /usr/bin/python3 -c "import csv,sys; n=max((int(x[sys.argv[2]]) for x in csv.DictReader(open(sys.argv[1]))), default=0); print('  ' + sys.argv[4], n); sys.exit(0 if n >= int(sys.argv[3]) else 1)" "$@"
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}

same_lockstep_cpu() {  # run folder: the plant's and the controller's logs name one same CPU (stack.lockstep_cpu shared)
  local p c
  p=$(sed -n 's/.*lockstep: every thread on CPU \([0-9]*\), shared.*/\1/p' "$1/logs/plant.log")
  c=$(sed -n 's/.*lockstep: every thread on CPU \([0-9]*\), shared.*/\1/p' "$1/logs/controller.log")
  echo "  plant on CPU ${p:-none}, controller on CPU ${c:-none}"
  [ -n "$p" ] && [ "$p" = "$c" ]
}

lockstep_vs_offline() {  # scenario duration events [--active]: events = the scenario's timeline size
  local sc=$1 dur=$2 events=$3 extra=("${@:4}")
  check "launch.sh runs $sc ${extra[*]} in lockstep and exits 0" \
    "$launch" --csv-topics --scenario "$sc" --mode lockstep --duration "$dur" --out "$work/stack" --domain "$domain" --bin "$bin" "${extra[@]}"
  check "no process is left behind" no_process_left "$work/stack"
  check "the plant and the controller ran every thread on one same CPU" same_lockstep_cpu "$work/stack"
  for f in run.mcap metrics.json timeseries.csv config.yaml logs/controller.log logs/plant.log logs/faults.log logs/monitor.log \
           topics/vehicle_state.csv topics/fault_command.csv topics/thruster_status.csv; do
    check "run folder has $f" test -s "$work/stack/$f"
  done
  # Lockstep is deterministic: the stack must reproduce the offline run of the configuration it ran
  # (the run folder's resolved config.yaml) byte for byte, and the README's command line as well.
  check "offline auv-sim runs the stack's resolved config.yaml" \
    "$bin/auv-sim" run --scenario "$work/stack/config.yaml" --out "$work/offline" --quiet
  check "offline auv-sim runs $sc ${extra[*]} by name" \
    "$bin/auv-sim" run --scenario "$sc" --duration "$dur" --out "$work/offline_named" --quiet "${extra[@]}"
  for off in offline offline_named; do
    for f in timeseries.csv metrics.json config.yaml; do
      check "stack $f equals $off $f byte for byte" cmp "$work/stack/$f" "$work/$off/$f"
    done
  done
  check "the recorder saw and the plant applied the whole $events-event timeline" \
    /usr/bin/python3 "$repo/tests/stack/check_timeline.py" "$work/stack" "$events"
  # The recording holds the whole run: its CSV export is the streamed topics/ byte for byte, and
  # the timeseries and metrics computed from it alone are the run's.
  check "auv-tap info finds run.mcap complete" "$bin/auv-tap" info "$work/stack/run.mcap"
  check "auv-tap export --csv of run.mcap" "$bin/auv-tap" export "$work/stack/run.mcap" --csv "$work/export"
  check "the recording's CSV export equals the streamed topics/ byte for byte" diff -r "$work/export" "$work/stack/topics"
  check "auv-tap export --run-folder of run.mcap" "$bin/auv-tap" export "$work/stack/run.mcap" --run-folder "$work/from_mcap"
  for f in timeseries.csv metrics.json config.yaml; do
    check "$f computed from run.mcap alone equals the run's byte for byte" cmp "$work/stack/$f" "$work/from_mcap/$f"
  done
}

case "$case_name" in
  lockstep_after_adhoc)
    # An ad hoc injector already holds one event (a timeline of one, after the run's end) when a
    # lockstep fault1 stack starts. The plant must still wait for fault1's whole timeline: each
    # injector's timeline is complete or the start waits (one injector's event is not another's).
    "$bin/auv-tap" echo fault --count 1 --duration 30 --domain "$domain" > "$work/adhoc_tap.log" 2>&1 &
    tp=$!
    "$bin/auv-faults" --thruster 5 --dead --at 1000 --allow-no-plant --exit-after 120 --domain "$domain" \
      > "$work/adhoc.log" 2>&1 &
    ap=$!
    check "the ad hoc event is on the topic before the stack starts" wait "$tp"
    check "launch.sh runs fault1 in lockstep beside the ad hoc injector" \
      "$launch" --csv-topics --scenario fault1 --mode lockstep --out "$work/stack" --domain "$domain" --bin "$bin"
    kill "$ap" 2>/dev/null; wait "$ap"
    check "offline auv-sim runs the stack's resolved config.yaml" \
      "$bin/auv-sim" run --scenario "$work/stack/config.yaml" --out "$work/offline" --quiet
    for f in timeseries.csv metrics.json; do
      check "stack $f equals offline $f byte for byte (fault1's timeline was applied from the start)" \
        cmp "$work/stack/$f" "$work/offline/$f"
    done
    ;;
  lockstep_fault1_lag)
    # The emulator with real thrusters' lag, dead band and curve (plant.thruster_response): the stack
    # still equals offline byte for byte, and its run folder carries the calibration it used.
    lockstep_vs_offline fault1-lag 60 2
    check "the run folder has the calibration the plant emulated" cmp "$work/stack/calibration.yaml" \
      "$work/offline/calibration.yaml"
    check "its config.yaml names that copy" grep -q "calibration: calibration.yaml" "$work/stack/config.yaml"
    # [issue 12 item 4] the robust mode against a 0.3 s lag: lag compensation and the dither run in the controller
    # process as offline, byte for byte, and the vehicle is back in both bands within the paper's 15 s.
    rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
    lockstep_vs_offline fault1-robust 40 2
    check "fault1-robust recovered within 15 s over DDS" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); print('   recovery', m['recovery_time_s']); sys.exit(0 if m['recovery_time_s'] is not None and m['recovery_time_s'] <= 15 else 1)" \
      "$work/stack/metrics.json"
    ;;
  lockstep_baselines)
    # [baseline] each baseline law through the same controller binary, configuration and topics: the
    # lockstep stack still equals offline byte for byte, and the run folder names the law that ran.
    for law in pid smc apism-no-rbf; do
      rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
      lockstep_vs_offline fault1 30 2 --controller "$law"
      check "$law: metrics.json names the law" grep -q "\"controller\": \"$law\"" "$work/stack/metrics.json"
      check "$law: the recorded commands name the law" grep -q ",$law," "$work/stack/topics/thruster_command.csv"
    done
    ;;
  lockstep_dead_pair)
    # [project] the rank guard over DDS: T1 and T2 die together; the active controller declares the reference
    # unreachable on ControllerStatus and the monitor raises its alarm; lockstep still equals offline.
    lockstep_vs_offline dead-pair 30 2 --active
    check "ControllerStatus declares x and yaw unreachable (unreachable_axes 33)" /usr/bin/python3 -c \
      "import csv,sys; sys.exit(0 if any(r['unreachable_axes'] == '33' for r in csv.DictReader(open(sys.argv[1]))) else 1)" \
      "$work/stack/topics/controller_status.csv"
    check "the monitor raised the unreachable alarm, naming the axes" grep -q "reference unreachable: x+yaw given up" \
      "$work/stack/topics/health_status.csv"
    # The authority check: the vertical four at 15 % keep full rank, but no command holds the depth any more.
    rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
    lockstep_vs_offline weak-vertical 25 4 --active
    check "ControllerStatus declares z, roll and pitch short and gives them up (short_axes, given_up_axes 28)" \
      /usr/bin/python3 -c "import csv,sys; sys.exit(0 if any(r['short_axes'] == '28' and r['given_up_axes'] == '28' \
for r in csv.DictReader(open(sys.argv[1]))) else 1)" "$work/stack/topics/controller_status.csv"
    check "the monitor raised the unreachable alarm for too little authority, naming what was given up" \
      grep -q "reference unreachable: too little authority on z+roll+pitch (z+roll+pitch given up)" \
      "$work/stack/topics/health_status.csv"
    ;;
  lockstep_fdi)
    # [project, issue 12] the motion estimator over DDS: the controller adds the null-space dither, the monitor runs
    # the estimator on the state and command topics and publishes ê and the thruster-fault alarm on HealthStatus;
    # with --active the controller allocates with its own estimate. Lockstep still equals offline byte for byte,
    # metrics.json's fdi included (and auv-tap export rebuilds it from run.mcap alone).
    lockstep_vs_offline fault1 40 2 --fdi
    check "metrics.json: fault1 detected within 0.5 s, isolated within 5 s, no false alarm" /usr/bin/python3 -c \
      "import json,sys; f=json.load(open(sys.argv[1]))['fdi']; print('  ', f); sys.exit(0 if f['detection_time_s'] is not None and f['detection_time_s'] < 0.5 and f['isolation_time_s'] is not None and f['isolation_time_s'] <= 5 and f['false_alarm_s'] is None else 1)" \
      "$work/stack/metrics.json"
    check "HealthStatus: the last motion estimate has T1 and T3 below 0.9, the others above 0.95" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if x['e_motion1']][-1]; e=[float(r['e_motion%d' % i]) for i in range(1, 9)]; print('  ', e); sys.exit(0 if e[0] < 0.9 and e[2] < 0.9 and all(e[i] > 0.95 for i in (1, 3, 4, 5, 6, 7)) else 1)" \
      "$work/stack/topics/health_status.csv"
    check "HealthStatus raised the thruster-fault alarm naming T1 and T3" /usr/bin/python3 -c \
      "import csv,sys; sys.exit(0 if any(int(x['alarms']) & 1024 and 'T1 ' in x['message'] and 'T3 ' in x['message'] for x in csv.DictReader(open(sys.argv[1]))) else 1)" \
      "$work/stack/topics/health_status.csv"
    rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
    lockstep_vs_offline fault1 40 2 --active --fdi
    check "--active --fdi: back in the pose band (0.01) within 6 s of the fault" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); print('   pose recovery', m['pose_recovery_time_s']); sys.exit(0 if m['pose_recovery_time_s'] is not None and m['pose_recovery_time_s'] <= 6 else 1)" \
      "$work/stack/metrics.json"
    check "--active --fdi: the controller read no thruster telemetry (the plant waited for the monitor's reader only)" \
      grep -q "1 telemetry reader(s)" "$work/stack/logs/plant.log"
    # What the issue asks of the estimator: the sampled state with 1e-3 sensor noise, added by the plant emulator.
    # The controller and the monitor's estimator see the noisy VehicleState; the row and the metrics judge the truth,
    # which only ThrusterStatus carries (true_eta, true_nu). Lockstep still equals offline byte for byte.
    rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
    lockstep_vs_offline fault1 40 2 --active --fdi --sensor-noise 0.001
    check "--sensor-noise: the published state is the truth plus noise of about 1e-3 (timeseries.csv holds the truth)" \
      /usr/bin/python3 "$repo/tests/stack/check_noise.py" "$work/stack" 0.001
    check "--active --fdi --sensor-noise: back in the pose band (0.01) within 6 s of the fault" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); print('   pose recovery', m['pose_recovery_time_s']); sys.exit(0 if m['pose_recovery_time_s'] is not None and m['pose_recovery_time_s'] <= 6 else 1)" \
      "$work/stack/metrics.json"
    # The uniform-loss mode (fault2-felt: the controller commands the felt yaw moment, the monitor's estimator walks
    # the thrusters' common factor), still byte for byte the offline run.
    rm -rf "$work/stack" "$work/offline" "$work/offline_named" "$work/export" "$work/from_mcap"
    lockstep_vs_offline fault2-felt 60 1 --active --sensor-noise 0.001
    check "fault2-felt: every motion estimate within 0.08 of the truth from the onset to 60 s" /usr/bin/python3 -c \
      "import json,sys; f=json.load(open(sys.argv[1]))['fdi']; print('  ', f['max_error_after_onset']); sys.exit(0 if f['max_error_after_onset'] is not None and f['max_error_after_onset'] <= 0.08 and f['false_alarm_s'] is None else 1)" \
      "$work/stack/metrics.json"
    check "HealthStatus: the last motion estimate has all eight within 0.03 of the truth (0.933 at 60 s)" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if x['e_motion1']][-1]; e=[float(r['e_motion%d' % i]) for i in range(1, 9)]; print('  ', e); sys.exit(0 if all(abs(x - (1 - 40 / 600)) < 0.03 for x in e) else 1)" \
      "$work/stack/topics/health_status.csv"
    ;;
  lockstep_fault1)
    lockstep_vs_offline fault1 150 2
    check "fault1 recovered within 15 s" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); sys.exit(0 if m['recovery_time_s'] is not None and m['recovery_time_s'] <= 15 else 1)" \
      "$work/stack/metrics.json"
    ;;
  lockstep_fault2)
    lockstep_vs_offline fault2 150 1
    check "fault2 holds the pose band to the end (150 s)" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); sys.exit(0 if m['hold_until_s'] is not None and m['hold_until_s'] >= 149.9 else 1)" \
      "$work/stack/metrics.json"
    ;;
  lockstep_active_dead)
    # [project] active allocation: Ê from thruster telemetry; still deterministic in lockstep.
    lockstep_vs_offline dead 60 1 --active
    check "the active stack recovered from the silent dead thruster" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); sys.exit(0 if m['recovery_time_s'] is not None and m['recovery_time_s'] <= 10 else 1)" \
      "$work/stack/metrics.json"
    check "the monitor's last HealthStatus estimates T6 dead (e_hat6 < 0.2) and T1 healthy" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if x['e_hat6']][-1]; sys.exit(0 if float(r['e_hat6']) < 0.2 and float(r['e_hat1']) > 0.9 else 1)" \
      "$work/stack/topics/health_status.csv"
    ;;
  realtime_fdi_noise)
    # [project, issue 12] the motion estimate on the wall clock: fault1 in real time, 40 s, with 1e-3 sensor noise
    # on the published state, --active --fdi (no telemetry). Measured here: noise sd 0.98-1.01e-3 per component,
    # detection 0.03 s, pose recovery 5.55-5.56 s (offline: 5.47 s) in three runs of 2026-12-24. The +-0.05 isolation
    # is not asked here: 6.04-6.19 s in those three (offline: 5.96 s); before the weight state w, 5.36 s, 5.63 s and
    # 16.92 s, the last with T1/T3 ending at 0.86/0.88 against 0.83. A realtime run that misses states feeds the
    # estimator other pairs than offline's, so its figures can differ. Asked: which thrusters, as lockstep's
    # HealthStatus check asks it. The limits leave this VM's stalls a margin; the figures are printed.
    check "launch.sh runs fault1 --active --fdi --sensor-noise 0.001 in realtime for 40 s" \
      "$launch" --csv-topics --scenario fault1 --mode realtime --duration 40 --active --fdi --sensor-noise 0.001 \
      --out "$work/stack" --domain "$domain" --bin "$bin"
    check "no process is left behind" no_process_left "$work/stack"
    check "the published state is the truth plus noise of about 1e-3" \
      /usr/bin/python3 "$repo/tests/stack/check_noise.py" "$work/stack" 0.001
    check "realtime: fault1 detected within 0.5 s, no false alarm, T1 and T3 end below 0.9 and the others above 0.95" \
      /usr/bin/python3 -c \
      "import json,sys; f=json.load(open(sys.argv[1]))['fdi']; print('  ', f); e=f['effectiveness_estimate']; sys.exit(0 if f['detection_time_s'] is not None and f['detection_time_s'] < 0.5 and f['false_alarm_s'] is None and e[0] < 0.9 and e[2] < 0.9 and all(e[i] > 0.95 for i in (1, 3, 4, 5, 6, 7)) else 1)" \
      "$work/stack/metrics.json"
    check "realtime: back in the pose band (0.01) within 8 s of the fault" /usr/bin/python3 -c \
      "import json,sys; m=json.load(open(sys.argv[1])); print('   pose recovery', m['pose_recovery_time_s']); sys.exit(0 if m['pose_recovery_time_s'] is not None and m['pose_recovery_time_s'] <= 8 else 1)" \
      "$work/stack/metrics.json"
    ;;
  realtime_healthy)
    # 30 s of wall-clock control at 100 Hz. This VM stalls up to ~65 ms now and then, so the test
    # asks for what the issue asks — the run settles into the band (10 s held) — with margin.
    check "launch.sh runs healthy in realtime for 30 s" \
      "$launch" --csv-topics --scenario healthy --mode realtime --duration 30 --out "$work/stack" --domain "$domain" --bin "$bin"
    check "no process is left behind" no_process_left "$work/stack"
    settle=$(json "$work/stack/metrics.json" settle_time_s)
    hold=$(json "$work/stack/metrics.json" hold_until_s)
    echo "  realtime: settle $settle s, hold until $hold s"
    check "realtime run settles within the band" test "$settle" != null
    check "realtime run settles before 20 s" /usr/bin/python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= 20 else 1)" "$settle"
    # The plant steps at 1 kHz but wakes only for a state due, a command or the failsafe: about 200
    # times a second at 100 Hz control, not once a step.
    check "the realtime plant woke for at most 0.3 of its 1 kHz steps" /usr/bin/python3 -c \
      "import re,sys; m=re.search(r': (\d+) steps,.* (\d+) realtime wake-ups', open(sys.argv[1]).read()); s,w=map(int,m.groups()); print('  plant', s, 'steps,', w, 'wake-ups'); sys.exit(0 if s >= 29000 and w <= 0.3 * s else 1)" \
      "$work/stack/logs/plant.log"
    check "the controller published its loop timing: mean period 9 to 12.5 ms (>= 80 % of 100 Hz, as the row count)" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if float(x['period_mean_ns']) > 0]; m=float(r[-1]['period_mean_ns'])*1e-6 if r else 0; print('  period mean', m, 'ms'); sys.exit(0 if 9 <= m <= 12.5 else 1)" \
      "$work/stack/topics/controller_status.csv"
    # Rows are states the controller answered. Two unsynchronised 100 Hz clocks plus this VM's stalls
    # lose 6-21 % of them (a fresh-clone CI run measured 2365 of 3000); the loop's own rate is the
    # check above. Answering every state is issue 10's target, not asserted here yet.
    check "the loop answered >= 70% of the control periods (rows)" /usr/bin/python3 -c \
      "import sys; n=sum(1 for _ in open(sys.argv[1])) - 1; print('  rows', n); sys.exit(0 if n >= 0.7 * 3000 else 1)" \
      "$work/stack/timeseries.csv"
    ;;
  bad_config)
    printf 'scenario: bad\nduration_s: 20\ncontroller:\n  k1: [1, 1, 1, 3, 3, 3]\n  k2: [0.01, 0.01, 0.01, 0.5, 0.5, 5.0]\n' > "$work/bad.yaml"
    "$launch" --csv-topics --scenario "$work/bad.yaml" --mode lockstep --out "$work/stack" --domain "$domain" --bin "$bin" 2> "$work/err.txt"
    r=$?
    cat "$work/err.txt"
    check "an invalid config exits with status 2" test "$r" -eq 2
    check "the error names the file" grep -q "bad.yaml" "$work/err.txt"
    check "the error names the key" grep -q "controller.k2\[5\]" "$work/err.txt"
    check "the error gives the reason" grep -q "k1² − 4·k2 must be >= 0" "$work/err.txt"
    check "no process was started" test ! -e "$work/stack/stack.pids"
    check "no process log was written" test ! -e "$work/stack/logs/plant.log"
    "$launch" --csv-topics --scenario no-such-scenario --mode lockstep --out "$work/stack2" --domain "$domain" --bin "$bin" 2> "$work/err2.txt"
    check "an unknown scenario exits with status 2" test "$?" -eq 2
    check "the error names the scenario" grep -q "no such scenario 'no-such-scenario'" "$work/err2.txt"
    ;;
  stop)
    # A realtime stack started in the background, seen by `status`, stopped by `stop`.
    "$launch" --csv-topics --scenario healthy --mode realtime --duration 600 --out "$work/stack" --domain "$domain" --bin "$bin" \
      > "$work/launch.out" 2>&1 &
    lp=$!
    # Wait (bounded) until the controller's commands are on the topic: the loop runs.
    "$bin/auv-tap" echo command --count 1 --duration 30 --domain "$domain" > /dev/null
    check "status reports a running stack" "$launch" status --out "$work/stack"
    check "stop stops it" "$launch" stop --out "$work/stack"
    wait $lp; r=$?
    echo "  launcher exited with $r"
    check "the launcher reports an interrupted run (130) with every process ended well" test "$r" -eq 130
    check "no process is left behind" no_process_left "$work/stack"
    check "the monitor still wrote the run folder" test -s "$work/stack/metrics.json"
    check "status now reports nothing running" bash -c "! '$launch' status --out '$work/stack'"
    ;;
  rejects_nonfinite)
    # A realtime stack under attack by a peer publishing NaN/Inf commands and states.
    "$launch" --csv-topics --scenario healthy --mode realtime --duration 8 --out "$work/stack" --domain "$domain" --bin "$bin" \
      > "$work/launch.out" 2>&1 &
    lp=$!
    # Wait (bounded) until the controller's commands are on the topic: the loop runs.
    "$bin/auv-tap" echo command --count 1 --duration 30 --domain "$domain" > /dev/null
    check "the rogue peer delivered its samples" "$bin/rogue_publisher" "$domain" 40
    wait $lp; r=$?
    cat "$work/launch.out"
    check "the stack still ended cleanly" test "$r" -eq 0
    check "no process is left behind" no_process_left "$work/stack"
    # Half the bad samples share vehicle 1's keep-last-1 instance, where a good sample may overwrite
    # one before it is read; the other half (vehicle 2) cannot be overwritten. None is ever applied.
    check "the plant counted the refused commands (ThrusterStatus.commands_rejected)" \
      csv_max_at_least "$work/stack/topics/thruster_status.csv" commands_rejected 15 "plant rejected"
    check "the controller refused and counted the bad states (ControllerStatus.nonfinite_rejected)" \
      csv_max_at_least "$work/stack/topics/controller_status.csv" nonfinite_rejected 15 "controller refused"
    check "the monitor's HealthStatus reported the rejected samples" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if 'samples rejected' in x['message']]; print('  health rows reporting rejections', len(r)); sys.exit(0 if r and int(r[-1]['alarms']) != 0 else 1)" \
      "$work/stack/topics/health_status.csv"
    check "no non-finite thrust ever reached a thruster" /usr/bin/python3 -c \
      "import csv,math,sys; rows=list(csv.DictReader(open(sys.argv[1]))); ok=all(math.isfinite(float(r[k])) for r in rows for k in r if k.startswith(('commanded','applied'))); sys.exit(0 if rows and ok else 1)" \
      "$work/stack/topics/thruster_status.csv"
    check "the controller kept tracking through it (position error < 10 cm after 6 s)" /usr/bin/python3 -c \
      "import csv,sys; r=[x for x in csv.DictReader(open(sys.argv[1])) if float(x['t']) >= 6]; e=max(abs(float(x[k])) for x in r for k in ('err_x','err_y','err_z')) if r else 1e9; print('  max position error after 6 s:', e); sys.exit(0 if e < 0.1 else 1)" \
      "$work/stack/timeseries.csv"
    ;;
  plant_sigterm)
    # A SIGTERM must end the plant promptly wherever it waits. The end-of-run wait for the
    # recorder's acknowledgements used to hold it up to 5 s per writer without looking at the stop
    # flag, and the startup wait up to --startup-timeout. A stalled recorder (a reliable reader that
    # never acknowledges) makes the first one certain instead of one run in four.
    bound_ms=3000  # the fix gives the recorder 200 ms, then Cyclone lingers up to 1 s on unacknowledged data
    "$bin/auv-sim" check --scenario fault1 --duration 3 --write "$work/config.yaml" > /dev/null
    common=(--scenario "$work/config.yaml" --domain "$domain")
    gone_within() {  # pid bound_ms: polls until the process is gone; prints the time taken in ms
      local p=$1 t0 t1; t0=$(date +%s%N)
      while kill -0 "$p" 2>/dev/null && [ $(( ($(date +%s%N) - t0) / 1000000 )) -lt 15000 ]; do sleep 0.01; done
      t1=$(date +%s%N); echo $(( (t1 - t0) / 1000000 ))
    }
    sigterm_check() {  # label pid: SIGTERM, then the exit must come within the bound and be 0
      local label=$1 p=$2 ms r
      kill -TERM "$p" 2>/dev/null
      ms=$(gone_within "$p")
      wait "$p"; r=$?
      echo "  $label: plant exited $r, $ms ms after SIGTERM"
      check "$label: the plant exits within $bound_ms ms of a SIGTERM" test "$ms" -le "$bound_ms"
      check "$label: the plant's exit status is 0" test "$r" -eq 0
    }
    wait_log() {  # file pattern pid: bounded wait (60 s) until pattern is in file or pid is gone
      for _ in $(seq 1 6000); do grep -q "$2" "$1" 2>/dev/null && return 0; kill -0 "$3" 2>/dev/null || return 1; sleep 0.01; done
      return 1
    }
    for i in 1 2 3 4; do
      run="$work/run$i"; mkdir -p "$run/logs"
      "$bin/stalled_reader" "$domain" > "$run/logs/stalled.log" 2>&1 & sp=$!
      "$bin/auv-monitor" "${common[@]}" --csv-topics --out "$run" > "$run/logs/monitor.log" 2>&1 & mp=$!
      "$bin/auv-faults" "${common[@]}" > "$run/logs/faults.log" 2>&1 & fp=$!
      "$bin/auv-controller" "${common[@]}" --mode lockstep > "$run/logs/controller.log" 2>&1 & cp=$!
      "$bin/auv-plant" "${common[@]}" --mode lockstep --expect-readers 2 --expect-faults > "$run/logs/plant.log" 2>&1 & pp=$!
      # The plant logs this line right after its last state's period: the moment the issue saw.
      check "run $i: the plant reached the end of its run" wait_log "$run/logs/plant.log" "lockstep: " $pp
      sigterm_check "run $i, right after the last state" $pp
      kill -TERM $mp $cp $fp $sp 2>/dev/null
      wait $mp $cp $fp $sp 2>/dev/null
    done
    # The startup wait: a plant whose peers never come.
    "$bin/auv-plant" "${common[@]}" --mode lockstep --expect-readers 2 --startup-timeout 60 > "$work/alone.log" 2>&1 & pp=$!
    check "a plant alone waits for its peers" wait_log "$work/alone.log" "waiting for" $pp
    sigterm_check "waiting for peers" $pp
    ;;
  *) echo "unknown case $case_name"; exit 2 ;;
esac
finish
