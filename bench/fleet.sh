#!/usr/bin/env bash
# A fleet on one machine (issue 10 item 5): for each N, deploy/launch.sh --vehicles N (realtime,
# healthy, 100 Hz) and, over the same seconds, cyclictest at 100 Hz (the kernel's floor at that load).
# For each N it prints and writes: misses (every vehicle's controller loop overruns + state deadline
# misses + plant failsafe trips, up to its last state), cross-talk (tests/fleet/check_fleet.py: applied
# commands of another vehicle), CPU per vehicle (utime+stime of every controller, plant and the monitor
# from /proc/PID/stat over the run, over N) and cyclictest's periods later than one 10 ms period.
#
#   bench/fleet.sh [--vehicles "1 4 8 16 32"] [--duration S] [--priority P] [--json FILE] [--domain D]
#                  [--bin DIR]
#
# --duration: simulated = wall seconds per N (default 20); --domain: default 199; --json: default
# bench/fleet.json; --priority P: every controller's and plant's thread at SCHED_FIFO P
# (stack.realtime, DDS's receive threads normal) and cyclictest at the same, its like for like (default:
# both at normal priority). max_vehicles_100hz_no_miss is the largest N (of those run, all smaller ones too)
# with no cross-talk whose worst vehicle's misses do not exceed cyclictest's late periods at that load
# (a VM stall delays every loop at once, as it does the one cyclictest thread);
# cpu_percent_per_vehicle_100hz is N = 1's. Run it alone on the machine: these are wall-time figures.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/.." && pwd)
fleets="1 4 8 16 32" duration=20 json="$here/fleet.json" domain=199 bin="$repo/build/bin" priority=""
usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
die() { printf 'fleet.sh: %s\n' "$1" >&2; exit "${2:-1}"; }
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --vehicles|--duration|--priority|--json|--domain|--bin) [ $# -ge 2 ] || die "$1 needs a value (see --help)" 2 ;;
    *) die "unknown argument '$1' (see --help)" 2 ;;
  esac
  case "$1" in
    --vehicles) fleets=$2 ;;
    --duration) duration=$2 ;;
    --priority) priority=$2 ;;
    --json) json=$2 ;;
    --domain) domain=$2 ;;
    --bin) bin=$2 ;;
  esac
  shift 2
done
for n in $fleets; do [[ "$n" =~ ^[1-9][0-9]*$ ]] || die "--vehicles takes whole numbers >= 1, not '$n'" 2; done
[[ "$duration" =~ ^[0-9]+$ ]] && [ "$duration" -ge 5 ] || die "--duration must be whole seconds >= 5, not '$duration'" 2
[ -z "$priority" ] || { [[ "$priority" =~ ^[0-9]+$ ]] && [ "$priority" -ge 1 ] && [ "$priority" -le 99 ]; } ||
  die "--priority must be a SCHED_FIFO priority in 1..99, not '$priority'" 2
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || die "--domain must be a number in 0..232, not '$domain'" 2
tck=$(getconf CLK_TCK)
work=$(mktemp -d "${TMPDIR:-/tmp}/auv-fleet.XXXXXX") || die "no temporary folder"
trap 'rm -rf "$work"' EXIT
export XDG_RUNTIME_DIR="$work"   # launch.sh's "last stack started" marker: this run's own

cpu_ticks() {  # pid: utime+stime (clock ticks), or nothing once it is gone
  local stat f
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  read -ra f <<< "${stat##*) }"
  echo $(( f[11] + f[12] ))
}

# Vehicle K flies healthy with controller.seed K: its RBF network starts from its own weights, so no
# two vehicles ever command the same thrust and check_fleet.py's match of applied commands by value is
# exact (with one scenario for all, identical commands made a recording's lost ones look like cross-talk).
scenarios=""
for k in $(seq 1 "$(tr ' ' '\n' <<< "$fleets" | sort -n | tail -n 1)"); do
  printf 'scenario: healthy-seed-%s\nduration_s: 150\nfaults: []\ncontroller: {seed: %s}\n' "$k" "$k" > "$work/vehicle$k.yaml"
  # 32 processes' DDS receive threads at SCHED_FIFO starve the rest (N = 16: 37 and 46 overruns, 2 and 3 with
  # dds_receive false, bench/README.md): a machine shared by many vehicles keeps them normal.
  [ -z "$priority" ] || printf 'stack: {realtime: {policy: fifo, priority: %s, dds_receive: false}}\n' "$priority" \
    >> "$work/vehicle$k.yaml"
  scenarios+="${scenarios:+,}$work/vehicle$k.yaml"
done

runs=() max_ok=0 broken=0 cpu1=null
for n in $fleets; do
  out="$work/n$n"
  late=null
  if command -v cyclictest > /dev/null; then
    # The kernel's floor at this load: a 100 Hz thread at the controllers' priority (--priority, else
    # normal), for the same seconds.
    cyclictest -q ${priority:+-p "$priority"} -i 10000 -D "${duration}s" -h 200000 --histfile="$work/hist$n" \
      > /dev/null 2>&1 &
    ct=$!
  fi
  "$repo/deploy/launch.sh" --vehicles "$n" --scenario "$scenarios" --mode realtime --duration "$duration" \
    --domain "$domain" --bin "$bin" --quiet --out "$out" > /dev/null 2> "$work/launch$n.err" &
  lp=$!
  # CPU: each process's ticks when first seen and when last seen alive (polled; the window is the run).
  declare -A first=() last=() t_first=() t_last=() kind=()
  while kill -0 "$lp" 2>/dev/null; do
    now=$(date +%s.%N)
    if [ -f "$out/stack.pids" ]; then
      while read -r name p _; do
        case "$name" in monitor|controller*|plant*) ;; *) continue ;; esac
        t=$(cpu_ticks "$p") || continue
        key="$name:$p"
        [ -n "${first[$key]:-}" ] || { first[$key]=$t; t_first[$key]=$now; kind[$key]=${name%%[0-9]*}; }
        last[$key]=$t; t_last[$key]=$now
      done < "$out/stack.pids"
    fi
    sleep 0.5
  done
  wait "$lp"; r=$?
  [ -n "${ct:-}" ] && { wait "$ct" 2>/dev/null; ct=""; }
  declare -A pct=([monitor]=0 [controller]=0 [plant]=0)
  for key in "${!first[@]}"; do
    pct[${kind[$key]}]=$(awk -v a="${first[$key]}" -v b="${last[$key]}" -v t0="${t_first[$key]}" -v t1="${t_last[$key]}" \
      -v hz="$tck" -v s="${pct[${kind[$key]}]}" 'BEGIN { d = t1 - t0; printf "%.3f", s + (d > 0 ? 100 * (b - a) / hz / d : 0) }')
  done
  unset first last t_first t_last kind
  per_vehicle=$(awk -v m="${pct[monitor]}" -v c="${pct[controller]}" -v p="${pct[plant]}" -v n="$n" \
    'BEGIN { printf "%.2f", (m + c + p) / n }')
  if [ "$r" -ne 0 ] && [ "$r" -ne 130 ]; then
    printf 'N = %s: launch.sh exited %s: %s\n' "$n" "$r" "$(tail -n 1 "$work/launch$n.err")" >&2
  fi
  python3 "$repo/tests/fleet/check_fleet.py" "$out" --vehicles "$n" --tap "$bin/auv-tap" --json "$work/check$n.json" \
    > "$work/check$n.out" 2>&1
  read -r misses overruns deadlines trips cross unmatched worst < <(python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
v = d["vehicles"]
keys = ("loop_overruns", "deadline_misses", "failsafe_trips")
o, m, t = (sum(x[k] for x in v) for k in keys)
print(o + m + t, o, m, t, d["cross_talk"], d["unmatched"], max(sum(x[k] for k in keys) for x in v))' \
    "$work/check$n.json" 2>/dev/null || echo "null null null null null null null")
  [ "${#misses}" -gt 0 ] || misses=null
  if [ -s "$work/hist$n" ]; then
    # Periods later than one 10 ms period: histogram rows above 10 000 µs, and the overflows.
    late=$(awk '/^#/ { if ($0 ~ /Histogram Overflows/) { sub(/.*: */, ""); o += $1 }; next }
                $1 + 0 > 10000 { s += $2 } END { print s + o }' "$work/hist$n")
  fi
  echo "N = $n: misses $misses, at most $worst for one vehicle (loop overruns $overruns, deadline misses $deadlines, failsafe trips $trips)," \
       "cyclictest late periods ${late}, cross-talk $cross (unmatched $unmatched), CPU per vehicle ${per_vehicle} %" \
       "(controllers ${pct[controller]} %, plants ${pct[plant]} %, monitor ${pct[monitor]} % of one core in all)"
  runs+=("{\"vehicles\": $n, \"misses\": $misses, \"misses_max_per_vehicle\": $worst, \"loop_overruns\": $overruns, \"deadline_misses\": $deadlines, \"failsafe_trips\": $trips, \"cyclictest_late_periods\": $late, \"cpu_percent_per_vehicle\": $per_vehicle, \"cpu_percent_controllers\": ${pct[controller]}, \"cpu_percent_plants\": ${pct[plant]}, \"cpu_percent_monitor\": ${pct[monitor]}, \"cross_talk\": $cross, \"unmatched\": $unmatched, \"launch_status\": $r}")
  [ "$n" -eq 1 ] && cpu1=$per_vehicle
  allowed=${late/null/0}
  # A VM stall delays every loop at once: one vehicle's misses stand beside the one cyclictest thread's.
  if [ "$broken" -eq 0 ] && [ "$worst" != null ] && [ "$worst" -le "$allowed" ] && [ "$cross" = 0 ]; then
    max_ok=$n
  else
    broken=1
  fi
  unset pct
done
{
  printf '{"runs": [\n'
  for i in "${!runs[@]}"; do printf '  %s%s\n' "${runs[$i]}" "$([ "$i" -lt $(( ${#runs[@]} - 1 )) ] && echo ,)"; done
  printf '],\n'
  printf ' "duration_s": %s,\n "fifo_priority": %s,\n "max_vehicles_100hz_no_miss": %s,\n "cpu_percent_per_vehicle_100hz": %s}\n' "$duration" "${priority:-null}" "$max_ok" "$cpu1"
} > "$json"
echo "max_vehicles_100hz_no_miss $max_ok, cpu_percent_per_vehicle_100hz $cpu1: $json"
