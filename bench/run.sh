#!/usr/bin/env bash
# Runs every performance measurement of issue 10 against its floor, in one run, and writes
# bench/results.json (the keys, a null where a measurement failed or its tool is missing) and
# bench/results.md (the machine, every figure beside its target and floor, what limits it, the
# profiles). Raw outputs stay in bench/results-work/.
#
#   bench/run.sh [--quick] [--domain D] [--build DIR] [--no-perf]
#
# --quick     short samples (a few minutes on a 2-core VM); without it, longer samples
# --domain D  the DDS domain of every stack process and ddsperf (default 197); run it inside your
#             own network namespace when others use the machine (ip netns exec NAME bench/run.sh)
# --build DIR the build folder (default build/); missing targets are built there (Release)
# --no-perf   skip the perf profiles
#
# Needs root (or CAP_SYS_NICE) for cyclictest's SCHED_FIFO: without it cyclictest runs at normal
# priority and results.md says so. A benchmark: it prints figures, it never fails on a target.
set -uo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
quick=0 domain=197 build="$repo/build" perf_on=1
usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --no-perf) perf_on=0 ;;
    --domain|--build)
      [ $# -ge 2 ] || { echo "run.sh: $1 needs a value (see bench/run.sh --help)" >&2; exit 2; }
      [ "$1" = --domain ] && domain=$2 || build=$(realpath -m "$2"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run.sh: unknown option '$1' (see bench/run.sh --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$domain" in ''|*[!0-9]*) echo "run.sh: --domain must be a number in 0..232, not '$domain'" >&2; exit 2 ;; esac
[ "$domain" -le 232 ] || { echo "run.sh: --domain must be a number in 0..232, not '$domain'" >&2; exit 2; }

# Sample sizes: quick | full.
if [ "$quick" -eq 1 ]; then
  reps=3 rtt_samples=20000 ddsperf_s=10 cyc_loops=10000 rt_s=10 lockstep_runs=1 offline_runs=5 rss_s=20
else
  reps=5 rtt_samples=200000 ddsperf_s=30 cyc_loops=60000 rt_s=60 lockstep_runs=3 offline_runs=10 rss_s=300
fi

log() { printf '[bench] %s\n' "$*" >&2; }
work="$repo/bench/results-work"
rm -rf "$work" && mkdir -p "$work"
notes="$work/notes.txt"  # "key<TAB>reason" for a figure not measured; read by results.py
: > "$notes"
note() { printf '%s\t%s\n' "$1" "$2" >> "$notes"; }
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
t_start=$(date +%s)

# ---- a fresh clone: packages, then the targets this script runs --------------------------------
bash "$repo/deploy/install-deps.sh" >&2 || log "install-deps failed: some figures may be missing"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null || { log "cmake failed"; exit 1; }
fi
targets=(bench_core bench_offline step_allocations loop_rtt auv-controller auv-plant auv-monitor auv-faults auv-sim auv-tap)
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" > "$work/build.log" 2>&1 \
  || { log "build failed: see $work/build.log"; exit 1; }
bin="$build/bin" bb="$build/bench"
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$repo/deploy/cyclonedds-loopback.xml}"

# Stops one process this script started (by pid), then reaps it.
stop_pid() { kill -TERM "$1" 2>/dev/null; wait "$1" 2>/dev/null; }

# ---- 1. the steps ------------------------------------------------------------------------------
log "steps: bench_core ($reps repetitions)"
core_filter='BM_ControllerStep$|BM_PlantStep$|BM_Rk4Only$|BM_MotionFdiUpdate$'
"$bb/bench_core" --benchmark_format=json --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_filter="$core_filter" > "$work/bench_core.json" 2> "$work/bench_core.err" \
  || note core "bench_core failed: $(tail -1 "$work/bench_core.err")"
"$bb/step_allocations" 10000 > "$work/step_allocations.json" 2>&1 || note allocations "step_allocations failed"

# ---- 2. the round trip against Cyclone's floor -------------------------------------------------
log "round trip: ddsperf ping/pong ${ddsperf_s} s, then loop_rtt $rtt_samples samples (domain $domain)"
# The payload of ddsperf's KS topic: VehicleState's size, as loop_rtt knows it.
state_bytes=$("$bb/loop_rtt" --sample-size)
ddsperf -i "$domain" -D $((ddsperf_s + 5)) pong > "$work/ddsperf_pong.txt" 2>&1 &
pong=$!
ddsperf -i "$domain" -D "$ddsperf_s" ping size "$state_bytes" > "$work/ddsperf_ping.txt" 2>&1 \
  || note ddsperf "ddsperf ping failed: $(tail -1 "$work/ddsperf_ping.txt")"
stop_pid "$pong"
# The same with waitset triggering: each sample handed from Cyclone's receive thread to an
# application thread, as the stack's processes take theirs (results.md only, half as long).
ddsperf -i "$domain" -D $((ddsperf_s / 2 + 5)) pong waitset > "$work/ddsperf_pong_waitset.txt" 2>&1 &
pong=$!
ddsperf -i "$domain" -D $((ddsperf_s / 2)) ping size "$state_bytes" waitset > "$work/ddsperf_ping_waitset.txt" 2>&1
stop_pid "$pong"
# fault1 with stack.lockstep_cpu any: the lockstep pair wherever the kernel puts it, beside the stack's own
# (shared: one CPU for both), for the round trip and the lockstep factor (results.md only).
any_cpu="$work/fault1_any_cpu.yaml"
"$bin/auv-sim" check --scenario fault1 --write "$any_cpu" > /dev/null 2>&1 \
  && sed -i 's/^  lockstep_cpu: shared$/  lockstep_cpu: any/' "$any_cpu" && grep -qx '  lockstep_cpu: any' "$any_cpu" \
  || { note lockstep_any "no fault1 configuration with stack.lockstep_cpu any: no comparison"; any_cpu=""; }
loop_rtt_run() {  # scenario json-name
  "$bin/auv-controller" --mode lockstep --scenario "$1" --domain "$domain" --log-level warn \
    > "$work/loop_controller.log" 2>&1 &
  local ctl=$!
  "$bb/loop_rtt" --scenario "$1" --domain "$domain" --samples "$rtt_samples" --json "$work/$2.json" \
    > /dev/null 2> "$work/$2.err" || note "$2" "loop_rtt failed: $(tail -1 "$work/$2.err")"
  stop_pid "$ctl"
}
loop_rtt_run fault1 loop_rtt
[ -z "$any_cpu" ] || loop_rtt_run "$any_cpu" loop_rtt_any_cpu

# ---- 3. real time against the kernel's floor ---------------------------------------------------
log "cyclictest: $cyc_loops loops at 1 kHz"
cyclictest -m -p 80 -i 1000 -l "$cyc_loops" -q -h 10000 > "$work/cyclictest.txt" 2> "$work/cyclictest.err"
if [ $? -ne 0 ] || ! grep -q '^# Max Latencies' "$work/cyclictest.txt"; then
  # SCHED_FIFO refused (no root, no CAP_SYS_NICE): the same loop at normal priority.
  echo "SCHED_FIFO 80 refused: $(tail -1 "$work/cyclictest.err"); ran at SCHED_OTHER" > "$work/cyclictest.fallback"
  cyclictest -m -i 1000 -l "$cyc_loops" -q -h 10000 > "$work/cyclictest.txt" 2>> "$work/cyclictest.err" \
    || note cyclictest "cyclictest failed: $(tail -1 "$work/cyclictest.err")"
fi
# The same at the same load as the loaded controller run below: stress-ng on every core.
log "cyclictest: $cyc_loops loops at 1 kHz, stress-ng --cpu $(nproc) beside it"
stress-ng --cpu "$(nproc)" --timeout $((cyc_loops / 1000 + 30))s > "$work/stress_cyclictest.log" 2>&1 &
lp=$!
cyc_args=(-m -p 80)
[ -f "$work/cyclictest.fallback" ] && cyc_args=(-m)
cyclictest "${cyc_args[@]}" -i 1000 -l "$cyc_loops" -q -h 10000 > "$work/cyclictest_loaded.txt" 2>> "$work/cyclictest.err"
stop_pid "$lp"
# The realtime controller's own timing (auv-controller --timing-out), once that option exists: plant
# and controller at 1 kHz (state and control), unloaded and with stress-ng on every core; then the
# stack's 100 Hz fault1 for the fraction of states answered. No fault service: timing only.
rt_run() {  # name scenario-file [load]
  local lp="" pl ctl
  if [ "${3:-}" = load ]; then
    stress-ng --cpu "$(nproc)" --timeout $((rt_s + 10))s > "$work/stress_$1.log" 2>&1 &
    lp=$!
  fi
  "$bin/auv-plant" --mode realtime --scenario "$2" --duration "$rt_s" --expect-readers 1 --domain "$domain" \
    > "$work/rt_plant_$1.log" 2>&1 &
  pl=$!
  "$bin/auv-controller" --mode realtime --scenario "$2" --domain "$domain" --timing-out "$work/rt_$1.json" \
    > "$work/rt_controller_$1.log" 2>&1 &
  ctl=$!
  wait "$pl" || note "rt_$1" "the realtime plant failed: $(tail -1 "$work/rt_plant_$1.log")"
  stop_pid "$ctl"
  [ -n "$lp" ] && stop_pid "$lp"
  [ -s "$work/rt_$1.json" ] || note "rt_$1" "auv-controller --timing-out wrote nothing: $(tail -1 "$work/rt_controller_$1.log")"
}
if "$bin/auv-controller" --help 2>/dev/null | grep -q -- '--timing-out'; then
  # fault1 at 1 kHz, the control thread at cyclictest's SCHED_FIFO 80 with locked memory (stack.realtime
  # falls back with one warning where that is refused, as cyclictest does above).
  { cat "$repo/deploy/scenarios/fault1.yaml"
    printf 'rates: {controller_hz: 1000, plant_hz: 1000}\n'
    printf 'stack:\n  state_rate_hz: 1000\n  realtime: {policy: fifo, priority: 80, lock_memory: true, cpu: -1}\n'
  } | sed 's/^scenario: .*/scenario: fault1-1khz/' > "$work/fault1_1khz.yaml"
  log "realtime controller at 1 kHz, $rt_s s unloaded, then $rt_s s with stress-ng --cpu $(nproc)"
  rt_run unloaded "$work/fault1_1khz.yaml"
  rt_run loaded "$work/fault1_1khz.yaml" load
  log "realtime fault1 at 100 Hz, $rt_s s: states answered"
  rt_run 100hz fault1
else
  for n in unloaded loaded 100hz; do
    note "rt_$n" "not yet measured: needs auv-controller --timing-out FILE (the realtime helper's part)"
  done
fi

# ---- 4. lockstep and offline, with profiles ----------------------------------------------------
perf_ok=0
if [ "$perf_on" -eq 1 ] && command -v perf > /dev/null && perf record -q -o "$work/perf.probe" -- true > /dev/null 2>&1; then
  perf_ok=1
else
  [ "$perf_on" -eq 1 ] && note perf "perf record refused or missing (perf_event_paranoid $(cat /proc/sys/kernel/perf_event_paranoid 2>/dev/null)): no profiles"
  [ "$perf_on" -eq 0 ] && note perf "profiles skipped (--no-perf)"
fi
rm -f "$work/perf.probe"
# Prints where a perf.data's time went: the share of each process and library, the top symbols
# (self time) of the processes named in $2 (comma-separated), and the project's functions with
# what they call (inclusive time: which part of the run costs what).
perf_top() {
  local squeeze='s/ {2,}/  /g; s/( +-)+ *$//; s/[[:space:]]*$//'
  echo "by process (% of all samples):"
  perf report -i "$1" --no-children -g none --sort comm --stdio --percent-limit 1 2>/dev/null | grep '%' | sed -E "$squeeze" | head -12
  echo "by library, in $2:"
  perf report -i "$1" --no-children -g none --comms "$2" --sort dso --stdio --percent-limit 1 2>/dev/null | grep '%' | sed -E "$squeeze" | head -12
  echo "top symbols, self time:"
  perf report -i "$1" --no-children -g none --comms "$2" --sort comm,dso,symbol --stdio --percent-limit 0.8 2>/dev/null \
    | grep '%' | sed -E "$squeeze" | cut -c1-160 | head -25
  echo "the project's functions (and Cyclone's, zstd's), inclusive time: children %, self % (DWARF call graphs):"
  perf report -i "$1" --children -g none --comms "$2" --sort comm,symbol --stdio --percent-limit 1 2>/dev/null \
    | grep '%' | grep -E 'auv::|ZSTD_compress|dds_(write|take)|ddsi_|sched_yield|main' | grep -v '\] std::' \
    | sed -E "$squeeze" | cut -c1-160 | head -30
}
log "lockstep fault1 over the four processes: $lockstep_runs run(s)"
for i in $(seq 1 "$lockstep_runs"); do
  "$repo/deploy/launch.sh" --scenario fault1 --mode lockstep --out "$work/lockstep$i" --bin "$bin" --domain "$domain" \
    --quiet > "$work/lockstep$i.log" 2>&1 || note lockstep "lockstep run $i failed: $(tail -1 "$work/lockstep$i.log")"
  sed -n 's/.*lockstep: .* (\([0-9.]*\)× real time).*/\1/p' "$work/lockstep$i/logs/plant.log" 2>/dev/null >> "$work/lockstep_factors.txt"
  [ -n "$any_cpu" ] || continue
  # In turn with the same stack on any CPU (stack.lockstep_cpu any): the same minutes' noise for both.
  "$repo/deploy/launch.sh" --scenario "$any_cpu" --mode lockstep --out "$work/lockstep_any$i" --bin "$bin" \
    --domain "$domain" --quiet > "$work/lockstep_any$i.log" 2>&1 \
    || note lockstep_any "run $i failed: $(tail -1 "$work/lockstep_any$i.log")"
  sed -n 's/.*lockstep: .* (\([0-9.]*\)× real time).*/\1/p' "$work/lockstep_any$i/logs/plant.log" 2>/dev/null \
    >> "$work/lockstep_any_factors.txt"
done
if [ "$perf_ok" -eq 1 ]; then
  log "perf: lockstep fault1"
  perf record -q -F 499 --call-graph dwarf,8192 -o "$work/perf_lockstep.data" -- "$repo/deploy/launch.sh" --scenario fault1 --mode lockstep \
    --out "$work/lockstep_perf" --bin "$bin" --domain "$domain" --quiet > /dev/null 2>&1
  perf_top "$work/perf_lockstep.data" auv-plant,auv-controller,auv-monitor,auv-faults > "$work/perf_lockstep.txt"
fi
log "offline fault1: auv-sim run, $offline_runs runs; bench_offline"
for i in $(seq 1 "$offline_runs"); do
  a=$(date +%s%N)
  "$bin/auv-sim" run --scenario fault1 --out "$work/offline$i" > "$work/offline$i.log" 2>&1 \
    || { note offline "auv-sim run failed: $(tail -1 "$work/offline$i.log")"; break; }
  b=$(date +%s%N)
  echo $((b - a)) >> "$work/offline_wall_ns.txt"
  [ "$i" -gt 1 ] && rm -rf "$work/offline$i"  # the first keeps its config.yaml (the duration)
done
"$bb/bench_offline" --benchmark_format=json > "$work/bench_offline.json" 2> "$work/bench_offline.err" \
  || note bench_offline "bench_offline failed: $(tail -1 "$work/bench_offline.err")"
if [ "$perf_ok" -eq 1 ]; then
  log "perf: offline fault1"
  perf record -q -F 999 --call-graph dwarf,16384 -o "$work/perf_offline.data" -- "$bin/auv-sim" run --scenario fault1 --out "$work/offline_perf" \
    > /dev/null 2>&1
  perf_top "$work/perf_offline.data" auv-sim > "$work/perf_offline.txt"
fi

# ---- 5. a fleet (bench/fleet.sh, once it exists) -----------------------------------------------
if [ -x "$repo/bench/fleet.sh" ]; then
  log "fleet: bench/fleet.sh"
  fq=()
  fleet_help=$("$repo/bench/fleet.sh" --help 2>&1)
  grep -q -- '--domain' <<< "$fleet_help" && fq+=(--domain "$domain")
  grep -q -- '--bin' <<< "$fleet_help" && fq+=(--bin "$bin")
  [ "$quick" -eq 1 ] && grep -q -- '--vehicles' <<< "$fleet_help" && fq+=(--vehicles "1 4 8 16")
  [ "$quick" -eq 1 ] && grep -q -- '--duration' <<< "$fleet_help" && fq+=(--duration 10)
  # As the 1 kHz loop above: the controllers at SCHED_FIFO 80 and cyclictest beside them at the same, when allowed.
  [ ! -f "$work/cyclictest.fallback" ] && grep -q -- '--priority' <<< "$fleet_help" && fq+=(--priority 80)
  "$repo/bench/fleet.sh" "${fq[@]}" --json "$work/fleet.json" > "$work/fleet.log" 2>&1 \
    || note fleet "bench/fleet.sh failed: $(tail -1 "$work/fleet.log")"
else
  note fleet "not yet measured: needs bench/fleet.sh --json FILE (the fleet helper's part)"
fi

# ---- 6. memory: peak RSS of each process of a realtime run -------------------------------------
log "memory: realtime fault1, $rss_s s (bench/memory.sh)"
"$repo/bench/memory.sh" --seconds "$rss_s" --domain "$domain" --bin "$bin" --out "$work" > "$work/memory.txt" \
  2> "$work/memory.err" || note memory "bench/memory.sh failed: $(tail -n 1 "$work/memory.err")"

# ---- results -----------------------------------------------------------------------------------
python3 "$repo/bench/results.py" --work "$work" --json "$repo/bench/results.json" --md "$repo/bench/results.md" \
  --started "$started" --seconds $(( $(date +%s) - t_start )) --quick "$quick" --domain "$domain" \
  --state-bytes "$state_bytes" --cyclic-loops "$cyc_loops" --rt-seconds "$rt_s" --rss-seconds "$rss_s"
