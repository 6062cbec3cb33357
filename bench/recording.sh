#!/usr/bin/env bash
# Benchmark: the run's recording (run.mcap) against the per-topic CSVs it replaced, in the same
# runs: the monitor records a lockstep fault1 into both (--csv-topics) and logs each sink's size and
# the wall time it spent writing it; then the same stack without the CSVs (the default) gives the
# lockstep speed each costs. Offline, auv-sim run with and without run.mcap.
# Usage: bench/recording.sh [RUNS] [BIN_DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=${1:-3}
bin=${2:-$repo/build/bin}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
factor() { sed -n 's/.*lockstep: .* (\([0-9.]*\)× real time).*/\1/p' "$1/logs/plant.log"; }
for i in $(seq 1 "$runs"); do
  "$repo/deploy/launch.sh" --scenario fault1 --mode lockstep --out "$work/both$i" --bin "$bin" --domain $((110 + i)) \
    --csv-topics > /dev/null 2>&1
  "$repo/deploy/launch.sh" --scenario fault1 --mode lockstep --out "$work/mcap$i" --bin "$bin" --domain $((120 + i)) > /dev/null 2>&1
  mcap=$(sed -n 's/.*recording .*: \([0-9.]*\) MB, \([0-9.]*\) s spent.*/\1 MB in \2 s/p' "$work/both$i/logs/monitor.log")
  csv=$(sed -n 's/.*topics CSV .*: \([0-9.]*\) MB, \([0-9.]*\) s spent.*/\1 MB in \2 s/p' "$work/both$i/logs/monitor.log")
  echo "run $i: run.mcap ${mcap}; topics/*.csv ${csv} (same run); lockstep $(factor "$work/both$i")× with both, $(factor "$work/mcap$i")× with run.mcap only"
done
for rec in "" --no-recording; do
  start=$(date +%s.%N)
  for i in $(seq 1 5); do "$bin/auv-sim" run --scenario fault1 --out "$work/off" --quiet $rec > /dev/null 2>&1; done
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" -v r="${rec:-with run.mcap}" 'BEGIN { printf "offline fault1 %s: %.0f ms a run, %.0f× real time\n", r, (b - a) * 200, 750 / (b - a) }'
done
echo "($(nproc) cores, $(uname -m), $(date -u +%F))"
