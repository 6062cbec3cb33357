#!/usr/bin/env bash
# The stack on two hosts (label `multihost`): controller and monitor in one network namespace, plant
# and fault service in another, joined by a veth pair, unicast discovery from
# deploy/make-dds-config.sh, multicast off (two_hosts.sh). Each case waits on events or simulated
# time (read from the stack's own topics), never on a fixed sleep; the 2 s of the pulled link is the
# fault itself. Every case prints its figures. A machine that refuses namespaces skips (exit 77).
#   multihost_test.sh CASE BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
case_name=$1 bin=$2 repo=$3 domain=$4 work=$5
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
figures="$here/multihost_figures.py"
# shellcheck source=../support/checks.sh
. "$here/../support/checks.sh"
# shellcheck source=two_hosts.sh
. "$here/two_hosts.sh"
rm -rf "$work"; mkdir -p "$work"
run="$work/stack"
finish() {
  local r=$?
  mh_cleanup
  [ "$r" -eq "$mh_skip_code" ] && exit "$r"
  ip netns list 2>/dev/null | grep -q "^mh$$[ab]\b" && { echo "FAIL a namespace of this test is left"; failed=$((failed + 1)); }
  checks_summary
  exit $?
}
trap finish EXIT
die() { echo "FAIL $*"; failed=$((failed + 1)); exit 1; }
trap 'die "stopped by a signal"' TERM INT   # a stopped test fails, and still removes its namespaces
stamp() { local t=$EPOCHREALTIME; printf -v "$1" '%s000' "${t/./}"; }   # wall clock, ns, without a fork
show() { echo "--- figures"; cat "$1"; echo "---"; }

# Simulated time, read without starting a participant per look (each new participant is discovery
# work for every process, and CPU the realtime loops on this 2-core VM then miss): from the line the
# plant logs at each quarter of the run, or from what status_probe prints on host B.
wait_log_time() {  # T: until the plant's log says "t = T / ... simulated" (T a quarter of the run)
  for _ in $(seq 1 1500); do
    grep -q "t = $1 / [0-9]* s simulated" "$run/logs/plant.log" 2>/dev/null && return 0
    kill -0 "$mh_plant" 2>/dev/null || die "the plant ended before t = $1 s"
    sleep 0.1   # polling the plant's log: its line is the event
  done
  die "t = $1 s never came"
}
wait_probe_time() {  # FILE T: until status_probe's newest line in FILE says t >= T
  local t
  for _ in $(seq 1 3000); do
    t=$(tail -n 1 "$1" 2>/dev/null | sed -n 's/^t=\([-+0-9.eE]*\) .*/\1/p')
    [ -n "$t" ] && awk -v t="$t" -v w="$2" 'BEGIN { exit !(t >= w) }' && return 0
    kill -0 "$mh_plant" 2>/dev/null || die "the plant ended before t = $2 s"
    sleep 0.02  # polling the probe's output: each sample (10 ms apart) is the event
  done
  die "t = $2 s never came"
}
metric() {  # key: a figure of the run's metrics.json ("null" when it has none)
  python3 -c "import json,sys; v=json.load(open(sys.argv[1])).get(sys.argv[2]); print('null' if v is None else v)" \
    "$run/metrics.json" "$1" 2>/dev/null || echo "none (no metrics.json)"
}
print_run() {  # the run's headline figures and what the plant saw of its commands
  local k
  for k in settle_time_s hold_until_s recovery_time_s rms_position_error_m; do echo "  $k $(metric "$k")"; done
  grep -hoE 'command age at the plant: .*' "$run/logs/plant.log" | sed 's/^/  /'
}
recovered_within() {  # S: fault1's recovery (metrics.json) within S seconds
  local r; r=$(metric recovery_time_s)
  echo "  recovery_time_s $r (bound $1 s)"
  [ "$r" != null ] && [ "${r#none}" = "$r" ] && awk -v r="$r" -v b="$1" 'BEGIN { exit !(r <= b) }'
}

# ddsperf_roundtrip HOST_PING HOST_PONG URI_PING URI_PONG LABEL: ddsperf ping/pong for 5 s; prints the
# median over the seconds of each per-second figure (after the first second) and fails with none.
ddsperf_roundtrip() {
  local ping_host=$1 pong_host=$2 label=$5 out="$work/ddsperf-$5" ns_ping ns_pong x pong
  read -r ns_ping x < <(mh_host "$ping_host")
  read -r ns_pong x < <(mh_host "$pong_host")
  CYCLONEDDS_URI=$4 ip netns exec "$ns_pong" ddsperf -i "$domain" -D 12 pong > "$out.pong" 2>&1 &
  pong=$!; mh_pids+=("$pong")
  # Ping waits (initwait) for its pong to match before it measures: the wait is on discovery, not on time.
  CYCLONEDDS_URI=$3 ip netns exec "$ns_ping" ddsperf -i "$domain" -D 6 -Qminmatch:1 -Qinitwait:5 ping > "$out.ping" 2>&1
  local r=$?
  mh_stop "$pong" > /dev/null
  awk -v label="$label" -v rc="$r" '
    / size [0-9]+ mean / {
      n++; if (n == 1) next                     # the first second includes the start
      for (i = 1; i <= NF; i++) {
        if ($i == "50%") p50[m] = $(i + 1) + 0
        if ($i == "90%") p90[m] = $(i + 1) + 0
        if ($i == "99%") p99[m] = $(i + 1) + 0
        if ($i == "cnt") cnt += $(i + 1)
      }
      m++
    }
    function median(a, k,   i, j, t) {
      for (i = 0; i < k; i++) for (j = i + 1; j < k; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
      return k % 2 ? a[int(k / 2)] : (a[k / 2 - 1] + a[k / 2]) / 2
    }
    END {
      if (m == 0) { printf "  %s: no round trip measured (ddsperf status %s)\n", label, rc; exit 1 }
      printf "  %s round trip: median %.1f us, p90 %.1f us, p99 %.1f us (medians of %d one-second figures), %d round trips\n",
             label, median(p50, m), median(p90, m), median(p99, m), m, cnt
    }' "$out.ping"
}

mh_up || die "could not set up the two hosts"
mh_args_a=() mh_args_b=() mh_secure=""

case "$case_name" in
  fault1)
    # fault1 in realtime across the veth, 60 s, each host behind the firewall docs/deployment.md
    # gives (input dropped but for the peer's DDS ports): the paper's figure (recovered within 15 s),
    # judged from metrics.json as tests/reliability judges it.
    check "host A behind the documented firewall" mh_firewall A "$mh_addr_b"
    check "host B behind the documented firewall" mh_firewall B "$mh_addr_a"
    mh_stack_start "$run" fault1 60 || die "the stack did not start"
    wait_log_time 15
    # The UDP ports each process bound (docs/deployment.md lists what to open).
    for h in A B; do
      read -r ns x < <(mh_host "$h")
      ip netns exec "$ns" ss -uanpH | awk -v h="$h" '{ split($NF, u, "\""); sub(/.*:/, "", $4); p[u[2]] = p[u[2]] " " $4 }
        END { for (n in p) printf "  host %s: %s binds UDP%s\n", h, n, p[n] }' | sort
    done
    check "the run ends well: the plant ends, every process stops cleanly" mh_stack_end 150
    print_run
    check "fault1 across two hosts recovers within 15 s" recovered_within 15
    check "the monitor on host A recorded the plant's state from host B" test -s "$run/topics/vehicle_state.csv"
    ;;
  roundtrip)
    # ddsperf ping (host A) / pong (host B) across the veth with the generated unicast configurations,
    # and on one host over loopback with the stack's default configuration, in the same run.
    loopback="file://$repo/deploy/cyclonedds-loopback.xml"
    check "a round trip across the veth (unicast configurations)" \
      ddsperf_roundtrip A B "file://$mh_xml_a" "file://$mh_xml_b" veth
    check "a round trip on one host over loopback" ddsperf_roundtrip A A "$loopback" "$loopback" loopback
    # The UDP ports Cyclone bound on host B (docs/deployment.md: the firewall's list), while a
    # participant runs there.
    mh_spawn p B /dev/null ddsperf -i "$domain" -D 3 pong   # its own pid: stopped below, never left behind
    ports=""
    for _ in $(seq 1 50); do
      ports=$(ip netns exec "$mh_ns_b" ss -uanpH 2>/dev/null | awk '/ddsperf/ { sub(/.*:/, "", $4); print $4 }' | sort -n | tr '\n' ' ')
      [ -n "$ports" ] && break
      sleep 0.1   # polling for the participant's sockets: their creation is the event
    done
    mh_stop "$p" > /dev/null
    check "nothing is left running on host B (the probe was the process itself, not a subshell)" \
      test -z "$(ip netns pids "$mh_ns_b")"
    base=$((7400 + 250 * domain))
    echo "  UDP ports bound on host B by one participant, domain $domain: $ports(7400 + 250·$domain = $base: discovery $((base + 10)), data $((base + 11)) for index 0)"
    check "the participant listens on the unicast discovery and data ports of index 0" \
      bash -c "grep -qw $((base + 10)) <<< '$ports' && grep -qw $((base + 11)) <<< '$ports'"
    ;;
  link_pull)
    # The link pulled (the veth set down on host A) for 2 s at t = 25 s of a healthy realtime run (late
    # enough that a VM stall at the start has settled out of the band check before it): the plant's
    # failsafe zeroes the thrusters (its log, its ThrusterStatus read on its own host), the monitor
    # reports plant-lost (health topic), and control resumes when the link returns: commands applied
    # again and tracking back in the 1 cm band.
    mh_stack_start "$run" healthy 55 || die "the stack did not start"
    # A reader on the plant's host sees the plant's ThrusterStatus while host A cannot.
    mh_spawn probe B "$work/status_probe.txt" "$bin/status_probe" "$domain"
    wait_probe_time "$work/status_probe.txt" 25
    stamp k; ip -n "$mh_ns_a" link set "$mh_dev_a" down || die "could not set $mh_dev_a down"
    sleep 2     # the fault: the link is down for 2 s
    stamp e; ip -n "$mh_ns_a" link set "$mh_dev_a" up || die "could not set $mh_dev_a up"
    check "the run ends well across the pulled link" mh_stack_end 150
    mh_stop "$probe" > /dev/null
    print_run
    grep -hE 'failsafe|failsafe trips' "$run/logs/plant.log" | sed 's/^/  plant: /'
    grep -hE 'health: alarms' "$run/logs/monitor.log" | sed 's/^/  monitor: /'
    # Bounds: the command timeout plus 50 ms of wake-up slack on this VM; plant-lost within the state
    # writer's liveliness lease plus the participant lease (kill_plant's bound); control back within
    # 3 s of the link (participant rediscovery over unicast); the band within 15 s.
    timeout_s=$(awk '/^stack:/ { s = 1 } s && /command_timeout_s:/ { print $2; exit }' "$run/stack-config.yaml")
    check "the figures meet their bounds" python3 "$figures" "$run" link-pull "$k" "$e" --status "$work/status_probe.txt" \
      --bound plant_failsafe_after_pull_s="$(awk -v t="$timeout_s" 'BEGIN { print t + 0.05 }')" \
      --bound host_b_failsafe_applied_max_n=0 --at-least host_b_failsafe_share_during_pull=0.9 \
      --bound monitor_plant_lost_after_s=1.2 --bound control_resumed_after_link_s=3 \
      --bound plant_commands_applied_again_after_link_s=3 --bound pose_band_back_after_link_s=15 \
      --bound max_pose_error_before_pull=0.01 > "$work/figures.txt"
    show "$work/figures.txt"
    ;;
  secure_fault1)
    # (d) fault1 as in case fault1, every process secured (authentication, access control,
    # encryption) with credentials from deploy/security/make-credentials.sh, over the same unicast
    # configurations (--secure appends each process's <Security> fragment to CYCLONEDDS_URI).
    make_credentials="$repo/deploy/security/make-credentials.sh"
    if [ ! -x "$make_credentials" ]; then
      echo "SKIPPED: $make_credentials is not in this tree yet (DDS Security, issue 14 item 1): the secured" \
           "two-host run needs its credentials"
      exit "$mh_skip_code"
    fi
    mh_secure="$work/credentials"
    vehicle=$("$bin/auv-sim" check --scenario fault1 --write "$work/probe.yaml" > /dev/null &&
              awk '/^stack:/ { s = 1 } s && /vehicle_id:/ { print $2; exit }' "$work/probe.yaml")
    check "credentials made for vehicle ${vehicle:-?}" "$make_credentials" --vehicle-id "${vehicle:-1}" --out "$mh_secure"
    mh_stack_start "$run" fault1 60 || die "the secured stack did not start"
    check "the secured run ends well across two hosts" mh_stack_end 180
    print_run
    check "secured fault1 across two hosts recovers within 15 s" recovered_within 15
    check "every process ran secured" bash -c "grep -l 'DDS Security: identity' '$run'/logs/{controller,plant,faults,monitor}.log | wc -l | grep -qx 4"
    ;;
  clock_skew_ahead|clock_skew_behind)
    # (e) the plant's host's clock 0.5 s ahead of (or behind) the controller's: namespaces share one
    # kernel clock, so the skew is configured (--clock-offset on host B's processes). The stack keeps
    # tracking (healthy, 30 s) AND the monitor raises the clock-skew alarm (seen live with auv-tap
    # and in the recorded health topic) AND the controller says what to fix.
    offset=+0.5; [ "$case_name" = clock_skew_behind ] && offset=-0.5
    duration=30
    mh_args_b=(--clock-offset "$offset")
    mh_stack_start "$run" healthy "$duration" || die "the stack did not start"
    mh_spawn health_tap A "$work/health_tap.txt" "$bin/auv-tap" echo health --duration $((duration + 30)) --timeout 60 --domain "$domain"
    check "the run ends well with host B's clock off by $offset s" mh_stack_end 120
    mh_stop "$health_tap" > /dev/null
    print_run
    grep -hE 'health: alarms' "$run/logs/monitor.log" | sed 's/^/  monitor: /'
    grep -hiE 'clock skew' "$run/logs/controller.log" | head -n 3 | sed 's/^/  controller: /'
    check "tracking holds: settled and held in the band to the end" python3 "$figures" "$run" clock-skew \
      --at-least hold_until_s="$(awk -v d="$duration" 'BEGIN { print d - 0.1 }')" \
      > "$work/figures.txt"
    show "$work/figures.txt"
    check "auv-tap echo health shows the clock-skew alarm" grep -qE 'alarms=[^ ]*clock-skew' "$work/health_tap.txt"
    check "the recorded health topic carries clock-skew" grep -qx 'clock_skew_alarm_recorded 1' "$work/figures.txt"
    check "the controller's log names the clock skew and what to fix (chrony or PTP)" \
      bash -c "grep -i 'clock skew' '$run/logs/controller.log' | grep -q 'chrony or PTP'"
    ;;
  *) echo "unknown case $case_name"; exit 2 ;;
esac
