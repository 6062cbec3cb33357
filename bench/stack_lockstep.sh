#!/usr/bin/env bash
# Benchmark: lockstep fault1 over the four processes, in simulated seconds per wall second
# (target ≥ 200×, issue 10). Prints each run's figure (the plant's own wall-clock measurement of the loop)
# and the median. Usage: bench/stack_lockstep.sh [RUNS] [BIN_DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=${1:-5}
bin=${2:-$repo/build/bin}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
factors=()
for i in $(seq 1 "$runs"); do
  start=$(date +%s.%N)
  "$repo/deploy/launch.sh" --scenario fault1 --mode lockstep --out "$work/run$i" --bin "$bin" --domain $((100 + i)) > /dev/null 2>&1
  end=$(date +%s.%N)
  f=$(sed -n 's/.*lockstep: .* (\([0-9.]*\)× real time).*/\1/p' "$work/run$i/logs/plant.log")
  whole=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.0f", 150 / (b - a) }')
  echo "run $i: loop ${f}× real time; whole launch (start, run, stop, files) ${whole}×"
  factors+=("$f")
done
median=$(printf '%s\n' "${factors[@]}" | sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
echo "lockstep fault1, 4 processes: median ${median}× real time over $runs runs ($(nproc) cores, $(uname -m))"
