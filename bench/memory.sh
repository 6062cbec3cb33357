#!/usr/bin/env bash
# The memory of each stack process over a realtime run (issue 10 item 6: at most 20 MB each, and
# flat over a 1-hour run, where a leak shows): deploy/launch.sh runs the scenario in real time while
# every process's VmHWM (peak) and VmRSS (now) are read from /proc each second.
#
#   bench/memory.sh [--seconds S] [--scenario NAME] [--domain D] [--bin DIR] [--out DIR]
#
# --seconds S   simulated (= wall) seconds of the run (default 3600)
# --scenario N  the scenario (default fault1)
# --domain D    its DDS domain (default 197, as bench/run.sh)
# --bin DIR     the stack's binaries (default build/bin)
# --out DIR     OUT/realtime is the run folder, OUT/realtime.log its launcher's log, OUT/rss.tsv the
#               samples (epoch s, process, VmHWM kB, VmRSS kB, RssAnon kB); default bench/memory-work
#
# Prints, per process, the peak, the RSS first, settled and last, and the growth in MB/h of the RSS and
# of its anonymous part, the heap, where a leak shows (the rest is shared libraries' pages, which grow as
# code runs the first time) (bench/rss.py). Exit 1 when the run failed or nothing was sampled. A benchmark: no target fails it.
set -uo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=3600 scenario=fault1 domain=197 bin="$repo/build/bin" out="$repo/bench/memory-work"
usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds|--scenario|--domain|--bin|--out)
      [ $# -ge 2 ] || { echo "memory.sh: $1 needs a value (see bench/memory.sh --help)" >&2; exit 2; }
      case "$1" in
        --seconds) seconds=$2 ;; --scenario) scenario=$2 ;; --domain) domain=$2 ;;
        --bin) bin=$(realpath -m "$2") ;; --out) out=$(realpath -m "$2") ;;
      esac
      shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "memory.sh: unknown option '$1' (see bench/memory.sh --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "memory.sh: --seconds must be a whole number > 0, not '$seconds'" >&2; exit 2; }
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] ||
  { echo "memory.sh: --domain must be a number in 0..232, not '$domain'" >&2; exit 2; }
[ -x "$bin/auv-plant" ] || { echo "memory.sh: no auv-plant in $bin (build first, or give --bin)" >&2; exit 2; }
rm -rf "$out/realtime" && mkdir -p "$out" || exit 2
echo "[memory] $scenario in real time for $seconds s on domain $domain; samples in $out/rss.tsv" >&2
"$repo/deploy/launch.sh" --scenario "$scenario" --mode realtime --duration "$seconds" --out "$out/realtime" \
  --bin "$bin" --domain "$domain" --quiet > "$out/realtime.log" 2>&1 &
launch=$!
trap 'kill -TERM "$launch" 2>/dev/null; wait "$launch"; exit 130' INT TERM
: > "$out/rss.tsv"
next_report=$(( $(date +%s) + 600 ))
while kill -0 "$launch" 2>/dev/null; do
  if [ -f "$out/realtime/stack.pids" ]; then
    while read -r name pid _; do
      [ "$name" = launch ] && continue
      s="/proc/$pid/status"
      [ -r "$s" ] || continue
      read -r hwm rss anon < <(awk '/^VmHWM:/ {h = $2} /^VmRSS:/ {r = $2} /^RssAnon:/ {a = $2} END {print h, r, a}' "$s")
      [ -n "$hwm" ] && printf '%s\t%s\t%s\t%s\t%s\n' "$(date +%s)" "$name" "$hwm" "$rss" "$anon" >> "$out/rss.tsv"
    done < "$out/realtime/stack.pids"
  fi
  if [ "$(date +%s)" -ge "$next_report" ]; then  # progress on a long run: the table so far
    echo "[memory] so far:" >&2; python3 "$repo/bench/rss.py" "$out/rss.tsv" >&2
    next_report=$(( next_report + 600 ))
  fi
  sleep 1
done
wait "$launch"; r=$?
[ "$r" -eq 0 ] || { echo "[memory] the realtime run failed (exit $r): $(tail -n 1 "$out/realtime.log")" >&2; exit 1; }
python3 "$repo/bench/rss.py" "$out/rss.tsv"
