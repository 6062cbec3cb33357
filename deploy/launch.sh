#!/usr/bin/env bash
# Starts the whole stack — monitor, fault service, controller, plant — on one configuration and one
# DDS domain, waits for the scenario's end (or Ctrl-C), stops every process cleanly and leaves the
# run folder behind: config.yaml, timeseries.csv, metrics.json, topics/, logs/.
#
#   deploy/launch.sh [run] --scenario NAME|FILE --mode lockstep|realtime --out DIR [--duration S] [--domain N]
#                    [--controller apism|apism-paper] [--allocation pseudo_inverse|minmax] [--active] [--bin DIR]
#   deploy/launch.sh status [--out DIR]     which processes of a stack are running
#   deploy/launch.sh stop   [--out DIR]     stop a running stack
#
# Exit status: 0 when every process ended well, 2 for a configuration that did not validate (no
# process is started then), 1 when any process failed.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/.." && pwd)
state_dir="${XDG_RUNTIME_DIR:-/tmp}/auv-stack-$(id -u)"
procs=(monitor faults controller plant)

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
log() { printf '[launch] %s\n' "$*" >&2; }
die() { log "error: $*"; exit "${2:-1}"; }

cmd=run
case "${1:-}" in
  run|status|stop) cmd=$1; shift ;;
  -h|--help) usage; exit 0 ;;
esac

scenario=fault1 mode=lockstep out="" duration="" domain="${AUV_DOMAIN:-}" controller="" allocation="" active=0
bin="${AUV_BIN:-$repo/build/bin}"
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=${2:?--scenario needs a value}; shift 2 ;;
    --mode) mode=${2:?--mode needs a value}; shift 2 ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --duration) duration=${2:?--duration needs a value}; shift 2 ;;
    --domain) domain=${2:?--domain needs a value}; shift 2 ;;
    --controller) controller=${2:?--controller needs a value}; shift 2 ;;
    --allocation) allocation=${2:?--allocation needs a value}; shift 2 ;;
    --active) active=1; shift ;;
    --bin) bin=${2:?--bin needs a value}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown argument '$1'" 2 ;;
  esac
done

alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }

# ---- status / stop -----------------------------------------------------------------------------
if [ "$cmd" != run ]; then
  if [ -z "$out" ]; then
    [ -f "$state_dir/last" ] || die "no stack was started here (give --out DIR)"
    out=$(cat "$state_dir/last")
  fi
  pidfile="$out/stack.pids"
  [ -f "$pidfile" ] || die "$pidfile: no stack state (was it started with --out $out?)"
  running=0
  while read -r name pid; do
    if alive "$pid"; then
      running=$((running + 1))
      [ "$cmd" = status ] && echo "$name $pid running"
    else
      [ "$cmd" = status ] && echo "$name $pid stopped"
    fi
  done < "$pidfile"
  if [ "$cmd" = status ]; then
    echo "run folder: $out"
    [ "$running" -gt 0 ]; exit $?
  fi
  launcher=$(awk '$1=="launch"{print $2}' "$pidfile")
  if alive "$launcher"; then
    kill -TERM "$launcher"   # the launcher stops its processes in order and writes the folder
    for _ in $(seq 1 300); do alive "$launcher" || break; sleep 0.1; done
  fi
  while read -r name pid; do alive "$pid" && kill -TERM "$pid"; done < "$pidfile"
  for _ in $(seq 1 50); do
    left=0; while read -r name pid; do alive "$pid" && left=1; done < "$pidfile"
    [ $left -eq 0 ] && break; sleep 0.1
  done
  while read -r name pid; do alive "$pid" && { log "$name did not stop: killing it"; kill -KILL "$pid"; }; done < "$pidfile"
  log "stack in $out stopped"
  exit 0
fi

# ---- run ---------------------------------------------------------------------------------------
[ -n "$out" ] || { usage >&2; die "--out DIR is required" 2; }
case "$mode" in lockstep|realtime) ;; *) die "--mode must be lockstep or realtime, not '$mode'" 2 ;; esac
[ -z "$domain" ] && domain=$(( ($$ % 200) + 1 ))
case "$domain" in ''|*[!0-9]*) die "--domain must be a number in 0..232" 2 ;; esac
[ "$domain" -le 232 ] || die "--domain must be a number in 0..232" 2
for b in auv-sim auv-monitor auv-faults auv-controller auv-plant; do
  [ -x "$bin/$b" ] || die "$bin/$b not found: build first (cmake --build build) or pass --bin DIR" 1
done
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$repo/deploy/cyclonedds-loopback.xml}"

mkdir -p "$out/logs" || die "cannot create $out/logs"
out=$(cd "$out" && pwd)
if [ -f "$out/stack.pids" ]; then
  while read -r name pid; do alive "$pid" && die "a stack is already running in $out ($name, pid $pid)"; done < "$out/stack.pids"
fi

# One configuration for every process: validated and resolved before anything starts.
config="$out/stack-config.yaml"
check_args=(check --scenario "$scenario" --write "$config")
[ -n "$duration" ] && check_args+=(--duration "$duration")
[ -n "$controller" ] && check_args+=(--controller "$controller")
[ -n "$allocation" ] && check_args+=(--allocation "$allocation")
[ "$active" -eq 1 ] && check_args+=(--active)
if ! summary=$("$bin/auv-sim" "${check_args[@]}" 2> "$out/logs/config-check.log"); then
  cat "$out/logs/config-check.log" >&2
  die "the configuration did not validate: no process was started" 2
fi
nfaults=$(sed -n 's/.* faults=\([0-9]*\).*/\1/p' <<< "$summary")
log "$summary; mode $mode, domain $domain, run folder $out"

declare -A pid rc
: > "$out/stack.pids"
echo "launch $$" >> "$out/stack.pids"
mkdir -p "$state_dir" && echo "$out" > "$state_dir/last"

start() {  # name, then the command
  local name=$1; shift
  "$@" > "$out/logs/$name.log" 2>&1 &
  pid[$name]=$!
  echo "$name ${pid[$name]}" >> "$out/stack.pids"
}

common=(--scenario "$config" --domain "$domain")
start monitor "$bin/auv-monitor" "${common[@]}" --out "$out"
start faults "$bin/auv-faults" "${common[@]}"
start controller "$bin/auv-controller" "${common[@]}" --mode "$mode"
plant_args=("${common[@]}" --mode "$mode" --expect-readers 2)
[ "${nfaults:-0}" -gt 0 ] && plant_args+=(--expect-faults)
start plant "$bin/auv-plant" "${plant_args[@]}"

stop_one() {  # name: TERM, then KILL after 15 s; records the exit status
  local name=$1 p=${pid[$1]:-}
  [ -n "$p" ] || return 0
  [ -n "${rc[$name]:-}" ] && return 0     # already ended and reaped
  alive "$p" && kill -TERM "$p" 2>/dev/null
  for _ in $(seq 1 150); do alive "$p" || break; sleep 0.1; done
  if alive "$p"; then
    log "$name did not stop within 15 s: killing it"
    kill -KILL "$p" 2>/dev/null
    rc[$name]=137
  fi
  wait "$p" 2>/dev/null; local r=$?
  [ -z "${rc[$name]:-}" ] && rc[$name]=$r
  return 0
}

interrupted=0
on_signal() { interrupted=1; log "interrupted: stopping the stack"; }
trap on_signal INT TERM

# The plant owns simulated time: the run ends when it does (or on Ctrl-C, or if a process dies).
name_of() { local n; for n in "${procs[@]}"; do [ "${pid[$n]}" = "$1" ] && echo "$n"; done; }
while [ $interrupted -eq 0 ]; do
  done_pid=""
  wait -n -p done_pid; r=$?
  [ -n "${done_pid:-}" ] || continue       # a trapped signal woke us
  name=$(name_of "$done_pid")
  rc[$name]=$r
  [ "$name" = plant ] && break
  log "$name exited early (status $r): stopping the stack"
  interrupted=1
done

stop_one plant
stop_one monitor       # writes timeseries.csv and metrics.json from what it recorded
stop_one controller
stop_one faults
trap - INT TERM

status=0
for name in "${procs[@]}"; do
  r=${rc[$name]:-0}
  if [ "$r" -ne 0 ]; then
    log "$name failed (status $r): see $out/logs/$name.log"
    status=1
  fi
done
if [ ! -s "$out/metrics.json" ]; then
  log "no metrics.json was written"
  status=1
fi
[ $interrupted -eq 1 ] && [ $status -eq 0 ] && status=130
if [ $status -eq 0 ]; then
  log "all processes ended cleanly"
  grep -E '"(settle_time_s|hold_until_s|recovery_time_s|rms_position_error_m)"' "$out/metrics.json" | sed 's/^ */[launch]   /' >&2
fi
echo "run folder: $out"
exit $status
