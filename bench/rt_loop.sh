#!/usr/bin/env bash
# The realtime controller at 1 kHz against the plant (rates.controller_hz and stack.state_rate_hz
# 1000, stack.realtime fifo), then cyclictest at the same rate, priority and CPU in the same
# minutes: the loop's timing figures (auv-controller --timing-out) beside the kernel's floor. The
# plant's thread and both processes' DDS receive threads run SCHED_FIFO too (stack.realtime.dds_receive).
# With --load, `stress-ng --cpu 2` runs beside both. Prints both and writes OUT/rt_loop.json.
#   bench/rt_loop.sh [--seconds S] [--load] [--priority P] [--cpu K] [--domain D] [--out DIR] [--bin DIR]
# The loop's period error is |period between law steps − 1 ms|, steps triggered by the plant's
# states: it holds the plant's timer latency, DDS delivery and our wake-up; cyclictest's latency
# is one thread's wake-up past its timer. Run it in a network namespace of your own (DDS).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=10 load=0 priority=80 cpu=-1 domain=199 out="" bin="$repo/build/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --load) load=1; shift; continue ;;
    --seconds|--priority|--cpu|--domain|--out|--bin) [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; } ;;
    *) echo "error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  case "$1" in
    --seconds) seconds=$2 ;; --priority) priority=$2 ;; --cpu) cpu=$2 ;; --domain) domain=$2 ;;
    --out) out=$2 ;; --bin) bin=$2 ;;
  esac
  shift 2
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 1 ]] || { echo "error: --seconds must be a whole number >= 1" >&2; exit 2; }
[[ "$priority" =~ ^[0-9]+$ && "$priority" -ge 1 && "$priority" -le 99 ]] || { echo "error: --priority must be 1..99" >&2; exit 2; }
[[ "$cpu" =~ ^-?[0-9]+$ ]] || { echo "error: --cpu must be a CPU index or -1" >&2; exit 2; }
for exe in auv-controller auv-plant; do
  [ -x "$bin/$exe" ] || { echo "error: $bin/$exe is missing (build it, or give --bin)" >&2; exit 2; }
done
command -v cyclictest > /dev/null || { echo "error: cyclictest is missing (Debian package rt-tests)" >&2; exit 2; }
if [ "$load" = 1 ]; then command -v stress-ng > /dev/null || { echo "error: stress-ng is missing" >&2; exit 2; }; fi
[ -n "$out" ] || out="$repo/bench/runs/rt-loop-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"

cat > "$out/rt_1khz.yaml" <<EOF
# bench/rt_loop.sh: the healthy run at 1 kHz, the controller's thread SCHED_FIFO $priority.
scenario: rt_1khz
duration_s: $seconds
faults: []
rates:
  controller_hz: 1000
  plant_hz: 1000
stack:
  state_rate_hz: 1000
  realtime:
    policy: fifo
    priority: $priority
    lock_memory: true
    cpu: $cpu
EOF

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done; }
trap cleanup EXIT
if [ "$load" = 1 ]; then
  stress-ng --cpu 2 --timeout $((2 * seconds + 30))s > "$out/stress-ng.log" 2>&1 &
  pids+=($!)
fi
label=$([ "$load" = 1 ] && echo "beside stress-ng --cpu 2" || echo "unloaded")
echo "1 kHz realtime loop for $seconds s ($label) on domain $domain into $out" >&2
"$bin/auv-controller" --scenario "$out/rt_1khz.yaml" --mode realtime --domain "$domain" \
  --timing-out "$out/controller_timing.json" > "$out/controller.log" 2>&1 &
controller=$!
pids+=("$controller")
"$bin/auv-plant" --scenario "$out/rt_1khz.yaml" --mode realtime --domain "$domain" --expect-readers 1 \
  > "$out/plant.log" 2>&1 || { echo "error: the plant failed (see $out/plant.log)" >&2; exit 1; }
kill -INT "$controller"
wait "$controller" || { echo "error: the controller failed (see $out/controller.log)" >&2; exit 1; }

affinity=()
[ "$cpu" -ge 0 ] && affinity=(-a "$cpu")
echo "cyclictest -m -p $priority -i 1000 -l $((seconds * 1000)) ${affinity[*]} ($label)" >&2
cyclictest -m -p "$priority" -i 1000 -l $((seconds * 1000)) "${affinity[@]}" -h 50000 -q \
  --json="$out/cyclictest.json" > "$out/cyclictest.out" 2>&1

python3 - "$out" "$load" "$priority" "$seconds" <<'EOF'
import json, math, sys
out, load, priority, seconds = sys.argv[1], sys.argv[2] == "1", int(sys.argv[3]), int(sys.argv[4])
loop = json.load(open(f"{out}/controller_timing.json"))
thread = json.load(open(f"{out}/cyclictest.json"))["thread"]["0"]
hist = sorted((int(us), n) for us, n in thread["histogram"].items())
total = thread["cycles"]
def quantile(q):
    rank, seen = max(1, math.ceil(q * total)), 0
    for us, n in hist:
        seen += n
        if seen >= rank:
            return float(us)
    return float(thread["max"])  # beyond the histogram's 50 ms
ct = {"p50": quantile(0.5), "p99": quantile(0.99), "max": float(thread["max"]), "cycles": total}
realtime = next((l.strip() for l in open(f"{out}/controller.log") if "stack.realtime" in l or "control thread:" in l), "")
fig = {"load": load, "seconds": seconds, "priority": priority, "loop": loop, "cyclictest_us": ct,
       "loop_p99_over_cyclictest_p99": loop["period_error_us"]["p99"] / ct["p99"] if ct["p99"] > 0 else None,
       "controller_realtime": realtime}
json.dump(fig, open(f"{out}/rt_loop.json", "w"), indent=2)
pe, cu = loop["period_error_us"], loop["compute_us"]
print(f"1 kHz loop ({'loaded' if load else 'unloaded'}, {seconds} s): {loop['periods']} periods, "
      f"period error p50 {pe['p50']:.1f} p99 {pe['p99']:.1f} max {pe['max']:.1f} us, misses {loop['misses']}; "
      f"compute p50 {cu['p50']:.1f} p99 {cu['p99']:.1f} max {cu['max']:.1f} us; states answered "
      f"{loop['states_answered']} of {loop['states_seen']} ({100 * loop['states_answered_fraction']:.2f} %)")
print(f"cyclictest at SCHED_FIFO {priority}, 1 kHz: {total} cycles, latency p50 {ct['p50']:.0f} p99 {ct['p99']:.0f} "
      f"max {ct['max']:.0f} us")
if fig["loop_p99_over_cyclictest_p99"] is not None:
    print(f"loop p99 / cyclictest p99 = {fig['loop_p99_over_cyclictest_p99']:.2f} (issue 10's target: <= 1.5)")
print(realtime)
EOF
