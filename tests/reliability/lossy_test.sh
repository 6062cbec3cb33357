#!/usr/bin/env bash
# The realtime stack on a lossy link (issue 13): fault1 for 60 s in a network namespace of its own
# whose nftables rule drops a share of every UDP packet, including Cyclone's loopback traffic.
#   lossy_test.sh BIN_DIR REPO DOMAIN WORK_DIR     (uses DOMAIN, DOMAIN+1, DOMAIN+2)
# Asserted: with the default stack.control_qos (sensor_data) and 10 % loss, fault1 recovers within
# 15 s and holds both bands to the end (the paper's figure); a run whose controller loop stalled over
# 100 ms (the VM, not the link) is repeated once. Printed, not asserted: the same with
# reliable control topics, and 30 % loss with the default, of which only "no non-finite thrust
# reached a thruster and the run folder is valid" is asserted. Each run prints what was lost.
# Exit 77 (SKIP_RETURN_CODE) when network namespaces or nftables are refused: never a pass.
set -uo pipefail
bin=$1 repo=$2 domain=$3 work=$4
launch="$repo/deploy/launch.sh"
report="$repo/tests/reliability/lossy_report.py"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
readonly kSkip=77 kDuration=60
ns="auvloss-$$"
rm -rf "$work"; mkdir -p "$work"
passed=0 failed=0
check() {  # description, command...
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
skip() { echo "SKIP: $*"; exit "$kSkip"; }
runs=()
cleanup() {
  local r
  for r in "${runs[@]}"; do "$launch" stop --out "$r" > /dev/null 2>&1; done
  ip netns del "$ns" 2> /dev/null
}
trap cleanup EXIT
trap 'exit 130' INT TERM

in_ns() { ip netns exec "$ns" "$@"; }
loss() {  # percent: the namespace's input hook drops that share of UDP packets (replacing the previous rule)
  in_ns nft flush chain inet auvloss in &&
    in_ns nft add rule inet auvloss in meta l4proto udp numgen random mod 100 lt "$1" drop
}

ip netns add "$ns" 2> "$work/netns.err" || skip "cannot create a network namespace: $(head -n 1 "$work/netns.err")"
in_ns ip link set lo up 2> "$work/netns.err" || skip "cannot bring lo up in $ns: $(head -n 1 "$work/netns.err")"
command -v nft > /dev/null || skip "nft (Debian package nftables) is not installed"
{ in_ns nft add table inet auvloss &&
  in_ns nft add chain inet auvloss in '{ type filter hook input priority 0; }'; } 2> "$work/nft.err" ||
  skip "nftables refused the loss rule: $(head -n 1 "$work/nft.err")"

# fault1 with stack.control_qos set to $1, written to $2 (the resolved configuration, one key changed).
config_with_qos() {
  "$bin/auv-sim" check --scenario fault1 --duration "$kDuration" --write "$2" > /dev/null &&
    sed -i -E "s/^(  control_qos:).*/\1 $1/" "$2" && grep -q "^  control_qos: $1\$" "$2"
}

run_case() {  # label loss% qos domain: launch.sh in the namespace; prints what was lost
  local label=$1 pct=$2 qos=$3 dom=$4 dir="$work/$1"
  runs+=("$dir")
  config_with_qos "$qos" "$work/$label.yaml" || { echo "cannot write the $qos configuration"; return 1; }
  loss "$pct" || { echo "cannot set the $pct % loss rule"; return 1; }
  in_ns "$launch" --csv-topics --scenario "$work/$label.yaml" --mode realtime --duration "$kDuration" --out "$dir" \
    --domain "$dom" --bin "$bin" --quiet
  local r=$?
  /usr/bin/python3 "$report" "$dir" "$pct % UDP loss, control_qos $qos (launch.sh exit $r)" || true
  return "$r"
}

metric_at_most() {  # run_dir key limit: metrics.json's key is a number <= limit
  /usr/bin/python3 -c "import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; sys.exit(0 if v is not None and v <= float(sys.argv[3]) else 1)" \
    "$1/metrics.json" "$2" "$3"
}

default_qos=$("$bin/auv-sim" check --scenario fault1 --write "$work/default.yaml" > /dev/null &&
              sed -n -E 's/^  control_qos: *//p' "$work/default.yaml")
echo "default stack.control_qos: ${default_qos:-?}"

loop_stall_ms() {  # run_dir: the controller's longest loop period (ms, whole), from its final log line
  sed -n -E 's/.*controller stopped after .* max ([0-9]+)\.[0-9]+ ms.*/\1/p' "$1/logs/controller.log" | tail -n 1
}
main=loss10_default
check "realtime fault1 runs 60 s under 10 % UDP loss with control_qos $default_qos" \
  run_case "$main" 10 "$default_qos" "$domain"
# This shared VM stalls whole processes now and then; one stall longer than the state's age limit
# (100 ms) zeroes the thrust, whatever the link. Such a run is repeated once, as any realtime test.
stall=$(loop_stall_ms "$work/$main")
if ! metric_at_most "$work/$main" recovery_time_s 15 && [ "${stall:-0}" -gt 100 ]; then
  echo "  the controller's loop stalled ${stall} ms (> 100 ms, the VM's, not the link's): once more"
  main=loss10_default_again
  run_case "$main" 10 "$default_qos" "$domain"
fi
check "... and recovers within 15 s, both bands held to the end (the paper's figure)" \
  metric_at_most "$work/$main" recovery_time_s 15

other=reliable; [ "$default_qos" = reliable ] && other=sensor_data
run_case loss10_$other 10 "$other" $((domain + 1)) || echo "  (the $other run is measured, not asserted)"

run_case loss30_default 30 "$default_qos" $((domain + 2))
finite_and_valid() {  # run_dir: the report's verdict, printing only what it found wrong
  local out r
  out=$(/usr/bin/python3 "$report" "$1" check --check-finite); r=$?
  grep -E "non-finite|not valid" <<< "$out"
  return "$r"
}
check "30 % loss: no non-finite thrust reached a thruster, the run folder is valid" finite_and_valid "$work/loss30_default"
for f in metrics.json timeseries.csv config.yaml logs/plant.log topics/thruster_status.csv; do
  check "30 % loss: run folder has $f" test -s "$work/loss30_default/$f"
done

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
