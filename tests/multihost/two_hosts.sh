# Two "computers" on one machine for the multihost tests (sourced by multihost_test.sh): two network
# namespaces joined by a veth pair, each with its own Cyclone DDS unicast configuration made by
# deploy/make-dds-config.sh, and the stack's processes started in them with the arguments
# deploy/launch.sh gives them. The vehicle side (host B: plant, fault service) and the control side
# (host A: controller, monitor) share nothing but the link.
#
# Needs: $bin, $repo, $domain, $work set by the caller; the caller's EXIT trap calls mh_cleanup.

mh_skip_code=77   # SKIP_RETURN_CODE of every multihost test: a machine that refuses namespaces skips
mh_ns_a="" mh_ns_b=""
mh_pids=()        # every process started here (killed by mh_cleanup if still running)

# mh_up: the namespaces, the link and the two configurations. Names come from this shell's pid, so
# two runs never meet; the addresses exist only inside the namespaces (10.77.0.1/30 and .2/30).
mh_up() {
  local why
  mh_ns_a="mh$$a" mh_ns_b="mh$$b"
  mh_dev_a="mh$$a0" mh_dev_b="mh$$b0"
  mh_addr_a=10.77.0.1 mh_addr_b=10.77.0.2
  if ! why=$(ip netns add "$mh_ns_a" 2>&1); then
    mh_ns_a="" mh_ns_b=""
    echo "SKIPPED: this machine refuses network namespaces ('ip netns add' as $(id -un): ${why:-no message});" \
         "the multihost tests need root or CAP_NET_ADMIN"
    exit "$mh_skip_code"
  fi
  ip netns add "$mh_ns_b" || return 1
  # Both ends are created inside their namespaces: the machine's own namespace never sees them.
  ip link add "$mh_dev_a" netns "$mh_ns_a" type veth peer name "$mh_dev_b" netns "$mh_ns_b" || return 1
  ip -n "$mh_ns_a" addr add "$mh_addr_a/30" dev "$mh_dev_a" &&
    ip -n "$mh_ns_b" addr add "$mh_addr_b/30" dev "$mh_dev_b" || return 1
  local ns
  for ns in "$mh_ns_a" "$mh_ns_b"; do ip -n "$ns" link set lo up || return 1; done
  ip -n "$mh_ns_a" link set "$mh_dev_a" up && ip -n "$mh_ns_b" link set "$mh_dev_b" up || return 1
  mh_xml_a="$work/cyclonedds-a.xml" mh_xml_b="$work/cyclonedds-b.xml"
  "$repo/deploy/make-dds-config.sh" --address "$mh_addr_a" --peer "$mh_addr_b" --out "$mh_xml_a" &&
    "$repo/deploy/make-dds-config.sh" --address "$mh_addr_b" --peer "$mh_addr_a" --out "$mh_xml_b" || return 1
  mh_max_index=$(sed -n 's:.*<MaxAutoParticipantIndex>\([0-9]*\)</MaxAutoParticipantIndex>.*:\1:p' "$mh_xml_a")
  echo "hosts: A $mh_ns_a ($mh_addr_a, controller + monitor), B $mh_ns_b ($mh_addr_b, plant + fault service)"
}

# mh_firewall HOST PEER_ADDR: loads the nftables example of docs/deployment.md on a host, for this
# test's peer and domain (its two `define` lines rewritten): the stack must pass behind exactly it.
mh_firewall() {
  local ns x base
  read -r ns x < <(mh_host "$1")
  base=$((7400 + 250 * domain))
  awk '/^```nft$/ { on = 1; next } on && /^```/ { exit } on' "$repo/docs/deployment.md" |
    sed -E -e "s/^define PEER = [^ ]+/define PEER = $2/" \
           -e "s/^define DDS_PORTS = [0-9]+-[0-9]+/define DDS_PORTS = $((base + 10))-$((base + 11 + 2 * mh_max_index))/" \
    > "$work/firewall-$1.nft"
  grep -q "^define PEER = $2\b" "$work/firewall-$1.nft" || { echo "docs/deployment.md: no nft example with 'define PEER'"; return 1; }
  ip netns exec "$ns" nft -f "$work/firewall-$1.nft" || return 1
  echo "host $1: firewall of docs/deployment.md loaded (peer $2, UDP $((base + 10))-$((base + 11 + 2 * mh_max_index)))"
}

# mh_cleanup: stops what is still running and removes both namespaces (the veth goes with them).
mh_cleanup() {
  local p
  for p in "${mh_pids[@]}"; do kill -0 "$p" 2>/dev/null && kill -TERM "$p" 2>/dev/null; done
  for _ in $(seq 1 50); do
    local left=0
    for p in "${mh_pids[@]}"; do kill -0 "$p" 2>/dev/null && left=1; done
    [ "$left" -eq 0 ] && break
    sleep 0.1
  done
  for p in "${mh_pids[@]}"; do kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null; done
  for p in "${mh_pids[@]}"; do wait "$p" 2>/dev/null; done
  mh_pids=()
  local ns
  for ns in "$mh_ns_a" "$mh_ns_b"; do
    [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null
  done
  mh_ns_a="" mh_ns_b=""
}

# mh_host A|B: the namespace (A or B) and the configuration of a host, as "ns xml".
mh_host() {
  case "$1" in
    A) echo "$mh_ns_a $mh_xml_a" ;;
    B) echo "$mh_ns_b $mh_xml_b" ;;
  esac
}

# mh_exec HOST CMD...: runs CMD on host A or B (in the foreground) with that host's DDS configuration.
mh_exec() {
  local ns xml
  read -r ns xml < <(mh_host "$1")
  shift
  CYCLONEDDS_URI="file://$xml" ip netns exec "$ns" "$@"
}

# mh_spawn VAR HOST LOG CMD...: starts CMD on a host in the background, output to LOG; its pid in VAR
# (`ip netns exec` execs the command: the pid is the process's own).
mh_spawn() {
  local -n _pid=$1
  local ns xml log=$3
  read -r ns xml < <(mh_host "$2")
  shift 3
  # Not through mh_exec: a backgrounded function is a subshell, and $! would be its pid.
  CYCLONEDDS_URI="file://$xml" ip netns exec "$ns" "$@" > "$log" 2>&1 &
  _pid=$!
  mh_pids+=("$_pid")
}

# mh_stop PID: SIGTERM, SIGKILL after 15 s (as deploy/launch.sh); returns the process's status.
mh_stop() {
  local p=$1
  kill -0 "$p" 2>/dev/null && kill -TERM "$p" 2>/dev/null
  for _ in $(seq 1 150); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$p" 2>/dev/null && { echo "pid $p did not stop within 15 s: killed"; kill -KILL "$p" 2>/dev/null; }
  wait "$p" 2>/dev/null
}

# mh_stack_start RUN SCENARIO DURATION: the four processes of a realtime stack split over the two
# hosts, with the arguments deploy/launch.sh gives them: controller and monitor (the recorder, at nice
# 10, into RUN) on A, plant and fault service on B. Extra arguments: $mh_args_a / $mh_args_b (arrays,
# e.g. --clock-offset for one host's processes), $mh_secure (a credentials folder: --secure).
mh_stack_start() {
  local run=$1 scenario=$2 duration=$3 summary nfaults
  mkdir -p "$run/logs"
  mh_config="$run/stack-config.yaml"
  summary=$("$bin/auv-sim" check --scenario "$scenario" --duration "$duration" --write "$mh_config") || return 1
  nfaults=$(sed -n 's/.* faults=\([0-9]*\).*/\1/p' <<< "$summary")
  local common=(--scenario "$mh_config" --domain "$domain")
  [ -n "${mh_secure:-}" ] && common+=(--secure "$mh_secure")
  local a=("${common[@]}" "${mh_args_a[@]}") b=("${common[@]}" "${mh_args_b[@]}")
  mh_spawn mh_monitor A "$run/logs/monitor.log" "$bin/auv-monitor" "${a[@]}" --mode realtime --out "$run" --csv-topics
  renice -n 10 -p "$mh_monitor" > /dev/null 2>&1
  mh_spawn mh_faults B "$run/logs/faults.log" "$bin/auv-faults" "${b[@]}"
  mh_spawn mh_controller A "$run/logs/controller.log" "$bin/auv-controller" "${a[@]}" --mode realtime
  local plant=("$bin/auv-plant" "${b[@]}" --mode realtime --expect-readers 2)
  [ "${nfaults:-0}" -gt 0 ] && plant+=(--expect-faults)
  mh_spawn mh_plant B "$run/logs/plant.log" "${plant[@]}"
  echo "stack: $summary; realtime, domain $domain, run folder $run"
}

# mh_stack_end LIMIT_S: waits for the plant's end (it owns the run's time), at most LIMIT_S of wall
# time, then stops the monitor (it writes timeseries.csv and metrics.json), the controller and the
# fault service, as deploy/launch.sh does. Fails when the plant did not end well or a process failed.
mh_stack_end() {
  local limit=$1 timer done_pid r ok=0
  sleep "$limit" & timer=$!
  wait -n -p done_pid "$mh_plant" "$timer"; r=$?
  if [ "${done_pid:-}" = "$timer" ]; then
    echo "the plant did not end within $limit s"
    ok=1
    mh_stop "$mh_plant"
  else
    kill "$timer" 2>/dev/null; wait "$timer" 2>/dev/null
    [ "$r" -eq 0 ] || { echo "the plant failed (status $r)"; ok=1; }
  fi
  local n p
  for n in monitor controller faults; do
    local -n _p="mh_$n"
    mh_stop "$_p"; r=$?
    [ "$r" -eq 0 ] || { echo "the $n failed (status $r)"; ok=1; }
    unset -n _p
  done
  return $ok
}
