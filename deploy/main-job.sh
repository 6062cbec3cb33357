#!/usr/bin/env bash
# The main job: install what is missing, build, run the whole multi-process stack (monitor, fault
# service, controller, plant) on the paper's scenarios — healthy and fault1, in lockstep — and
# end with the report. Usage: deploy/main-job.sh [--scenario fault1|fault2|…] [--out DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=fault1
out="$repo/runs/$(date +%Y%m%d-%H%M%S)"
usage_error() { echo "main-job: error: $1 (see deploy/main-job.sh --help)" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# //'; exit 0 ;;
    --scenario|--out) [ $# -ge 2 ] && [ -n "$2" ] || usage_error "$1 needs a value" ;;
    *) usage_error "unknown argument '$1'" ;;
  esac
  case "$1" in
    --scenario) scenario=$2 ;;
    --out) out=$2 ;;
  esac
  shift 2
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
