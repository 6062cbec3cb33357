#!/usr/bin/env bash
# The main job: install what is missing, build, run the whole multi-process stack (monitor, fault
# service, controller, plant) on the paper's scenarios — healthy and fault1, in lockstep — and
# end with the report. Usage: deploy/main-job.sh [--scenario fault1|fault2|…] [--out DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=fault1
out="$repo/runs/$(date +%Y%m%d-%H%M%S)"
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# //'; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
bash "$repo/deploy/build.sh"
mkdir -p "$out"
# The healthy run is the reference the report overlays on the faulty one (paper Figs 4–11).
for sc in healthy "$scenario"; do
  "$repo/deploy/launch.sh" --scenario "$sc" --mode lockstep --out "$out/$sc"
done
"$repo/build/bin/auv-report" "$out/$scenario" --healthy "$out/healthy" --compare-out "$out/comparison.md"
echo
echo "report: $out/$scenario/report.md"
