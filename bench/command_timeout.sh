#!/usr/bin/env bash
# Chooses stack.command_timeout_s from data: runs the healthy stack in realtime (default 600 s, the
# issue's 10 minutes) and reads the plant's measured age of the newest command at each of its
# steps. A timeout just above the largest age seen is the shortest with zero false trips in that
# run; the recommended one is the first candidate at or above twice that age (a run is a sample,
# not a bound). The figures go to stdout and, as JSON, to OUT/command_timeout.json.
#   bench/command_timeout.sh [--duration S] [--out DIR] [--domain N]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
duration=600 out="" domain=$(( ($$ % 50) + 150 ))
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --duration|--out|--domain) [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; } ;;
    *) echo "error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  case "$1" in --duration) duration=$2 ;; --out) out=$2 ;; --domain) domain=$2 ;; esac
  shift 2
done
[ -n "$out" ] || out="$repo/bench/runs/command-timeout-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
echo "healthy realtime run of $duration s on domain $domain into $out (progress every 60 s)" >&2
"$repo/deploy/launch.sh" --scenario healthy --mode realtime --duration "$duration" --domain "$domain" \
  --out "$out/run" --progress 60
line=$(grep 'command age at the plant' "$out/run/logs/plant.log" | tail -n 1)
[ -n "$line" ] || { echo "error: the plant logged no command ages ($out/run/logs/plant.log)" >&2; exit 1; }
python3 - "$line" "$duration" "$out/command_timeout.json" <<'EOF'
import json, re, sys
line, duration, path = sys.argv[1], float(sys.argv[2]), sys.argv[3]
num = lambda key: float(re.search(key + r" ([0-9.]+) ms", line).group(1)) * 1e-3
fig = {"duration_s": duration, "command_age_p50_s": num("p50"), "command_age_p99_s": num("p99"),
       "command_age_p999_s": num("p99.9"), "command_age_max_s": num("max"),
       "steps": int(re.search(r"over ([0-9]+) steps", line).group(1)),
       "failsafe_trips_at_current_timeout": int(re.search(r"; ([0-9]+) failsafe trips", line).group(1))}
candidates = [0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0]
fig["shortest_timeout_without_false_trips_s"] = next((c for c in candidates if c > fig["command_age_max_s"]), None)
fig["recommended_timeout_s"] = next((c for c in candidates if c >= 2 * fig["command_age_max_s"]), None)
json.dump(fig, open(path, "w"), indent=2)
for k, v in fig.items():
    print(k, v)
EOF
