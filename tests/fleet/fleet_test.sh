#!/usr/bin/env bash
# Three vehicles on one domain (deploy/launch.sh --vehicles 3, realtime, 10 s simulated): a healthy
# helix, the helix with thruster 3 dead from 1 s, a held point with thruster 5 stuck at +40 N from 1 s.
# check_fleet.py asserts that each vehicle's plant applied only its own commands (none of another's),
# each recording holds only its vehicle's samples, each fault reached its vehicle only, and each vehicle
# tracks its own reference. The run ends on simulated time (the plants' end), never on a sleep.
#   fleet_test.sh BIN_DIR REPO DOMAIN WORK_DIR
set -uo pipefail
bin=$1 repo=$2 domain=$3 work=$4
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf "$work"; mkdir -p "$work/runtime"
export XDG_RUNTIME_DIR="$work/runtime"   # launch.sh's "last stack started" marker: this test's own
unset AUV_DOMAIN
# Readers from outside the fleet. In vehicle 2's partition (stack.own_partition): they get vehicle 2's
# states and health and no other's. In every vehicle's partition (vehicle-*): all three vehicles'
# states. Each ends on its Nth sample (or exits 3 if none comes within 60 s).
start_tap() {  # start_tap NAME TOPIC PARTITION COUNT
  "$bin/auv-tap" echo "$2" --partition "$3" --count "$4" --timeout 60 --domain "$domain" \
    > "$work/tap-$1.out" 2> "$work/tap-$1.err" &
  tap_pid[$1]=$!
}
declare -A tap_pid
start_tap vehicle-2 state vehicle-2 20
start_tap health-2 health vehicle-2 5
start_tap all state 'vehicle-*' 600
# Not --quiet: the launcher's progress taps must find the fleet's ControllerStatus in its partitions.
"$repo/deploy/launch.sh" --vehicles 3 --mode realtime --domain "$domain" --bin "$bin" --progress 2 \
  --scenario "$here/fleet-helix.yaml,$here/fleet-dead.yaml,$here/fleet-hold.yaml" --out "$work/run" \
  > "$work/launch.out" 2> "$work/launch.err"
r=$?
if [ "$r" -ne 0 ]; then
  echo "FAIL launch.sh --vehicles 3 exited $r"; sed 's/^/  | /' "$work/launch.err"
  tail -n 20 "$work/run/logs/monitor.log" 2>/dev/null | sed 's/^/  monitor | /'
  exit 1
fi
echo "PASS launch.sh --vehicles 3 ended cleanly"
for k in 1 2 3; do
  grep -qx '  own_partition: true' "$work/run/vehicle-$k/config.yaml" ||
    { echo "FAIL vehicle $k's config.yaml does not say stack.own_partition: true"; exit 1; }
done
# check_tap NAME MSG WANT: the tap read all its samples, and they came from vehicles WANT only.
check_tap() {
  wait "${tap_pid[$1]}"; local tr=$?
  local ids; ids=$(grep -oE "^$2 vid=[0-9]+" "$work/tap-$1.out" | sed "s/^$2 vid=//" | sort -u | tr '\n' ' ')
  if [ "$tr" -eq 0 ] && [ "$ids" = "$3 " ]; then
    echo "PASS tap $1 read every $2 it waited for, of vehicles $ids"
  else
    echo "FAIL tap $1 (exit $tr): $2 samples of vehicles ${ids:-none}, not $3"
    sed 's/^/  | /' "$work/tap-$1.err"; exit 1
  fi
}
check_tap vehicle-2 VehicleState 2
check_tap health-2 HealthStatus 2   # the monitor writes each vehicle's health in its own partition
check_tap all VehicleState "1 2 3"
# Each plant's states were matched by its own controller, the monitor and the taps in its partition,
# never by another vehicle's controller (in the default partition all three controllers match all plants).
for k in 1 2 3; do
  want=3; [ "$k" -eq 2 ] && want=4   # controller k, the monitor, vehicle-*; vehicle 2 also the vehicle-2 tap
  got=$(sed -nE 's/.* ([0-9]+) state reader\(s\) and [0-9]+ command writer\(s\) matched over the run.*/\1/p' \
    "$work/run/vehicle-$k/logs/plant.log")
  [ "$got" = "$want" ] || { echo "FAIL plant $k's state writer matched ${got:-no count of} readers, not $want"; exit 1; }
done
echo "PASS each plant's states matched its own controller, the monitor and the taps in its partition only"
progress=$(grep -cE '^\[launch\] t = [0-9.]+ / [0-9.]+ s simulated' "$work/launch.err")
if [ "$progress" -ge 1 ]; then
  echo "PASS the launcher's progress read the fleet's partitions ($progress progress lines)"
else
  echo "FAIL no progress line with the simulated time: the launcher's taps missed the fleet's partitions"
  sed 's/^/  | /' "$work/launch.err"; exit 1
fi
grep -E '\] recorded ' "$work/run/logs/monitor.log" | sed -E 's/^(\[[^]]*\] ){3}/monitor: /'
# Mean position error over the last 2 s, against each vehicle's own reference: 0.02-0.05 m on the
# helices, 0.15 m holding the point with a thruster stuck (offline the same); vehicle 3's point is
# about 1 m from the helix then, so a vehicle steered by another's commands would be far off.
python3 "$here/check_fleet.py" "$work/run" --vehicles 3 --tap "$bin/auv-tap" \
  --dead 2:3:1 --stuck 3:5:40:1 --tracking 0.35
