#!/usr/bin/env bash
# Starts the whole stack — monitor, fault service, controller, plant — on one configuration and one
# DDS domain, waits for the scenario's end (or Ctrl-C), stops every process cleanly and leaves the
# run folder behind: run.mcap (every topic), config.yaml, timeseries.csv, metrics.json, logs/.
#
#   deploy/launch.sh [run] --scenario NAME|FILE --mode lockstep|realtime --out DIR [--duration S] [--domain N]
#                    [--controller apism|apism-paper|apism-no-rbf|smc|pid] [--allocation pseudo_inverse|minmax|scaled|prioritized] [--active] [--fdi] [--sensor-noise S] [--bin DIR]
#                    [--progress S] [--quiet] [--respawn NAMES] [--respawn-delay S] [--respawn-max N]
#                    [--plant emulator|bridge] [--bridge-config F] [--nav-replay FILE] [--arm] [--csv-topics]
#                    [--secure DIR] [--vehicles N]
#   deploy/launch.sh status [--out DIR]     which processes of a stack are running (exit 0: some are)
#   deploy/launch.sh stop   [--out DIR]     stop a running stack
#
# While the stack runs it prints, every --progress seconds (default 5), the simulated time, the
# real-time factor and the alarms, read from the stack's ControllerStatus and HealthStatus topics;
# --quiet prints errors only. Without --domain: $AUV_DOMAIN, else a domain derived from this
# process's id (printed at the start). The DDS configuration is the one every process and tool of
# the project finds by itself (deploy/cyclonedds-loopback.xml unless CYCLONEDDS_URI says otherwise).
# status and stop act only on processes that are still the ones started (pid and start time).
#
# --active allocates with Ê from the thruster telemetry. --fdi turns the motion estimator on
# (fdi.enabled): the controller adds the null-space dither, the monitor publishes ê and the
# thruster-fault alarm on HealthStatus and scores it in metrics.json; with --active the controller
# allocates with its own motion estimate instead of telemetry. --sensor-noise S has the plant emulator
# publish the state with Gaussian noise of σ S (m, rad, m/s, rad/s; plant.sensor_noise): the controller
# and the estimator see the noisy state, the metrics judge the true one (ThrusterStatus true_eta/true_nu).
#
# --respawn controller,faults,monitor (any of those and plant) restarts a process that fails (a
# crash, a kill, a non-zero exit), like ROS 2 launch's respawn or systemd's Restart=on-failure,
# while the others keep running: after --respawn-delay S (default 0.5), doubled after each
# restart that follows a run shorter than 10 s, at most 8 s; after --respawn-max N restarts of
# one process (default 10) the stack stops. Without it, any process that exits early stops the
# stack. A restarted monitor records into a new segment (segment-2/, … of the run folder).
#
# --plant bridge (realtime only) puts the hardware bridge in the plant emulator's place: auv-bridge
# with the bridge configuration --bridge-config F (validated before any process starts, exit 2), and,
# with --nav-replay FILE (a run's timeseries.csv or topics/vehicle_state.csv), auv-nav replaying that
# track as the navigation source; the same controller and monitor, the fault service only when the
# scenario has faults. The replay's end ends the run. Without --nav-replay, the bridge runs for
# --duration (or until stopped) and a navigation source of your own (a DVL/INS process, see
# bridge/README.md) must publish VehicleState on the domain: with none, nothing is recorded and the
# run fails. --arm asks the bridge to arm once everything is up (auv-bridge arm) and fails the
# run if it does not confirm; without it the bridge stays disarmed, outputs neutral. Every run writes
# binaries.txt into the run folder: each process's executable, its sha256 and its size.
#
# --secure DIR runs every process (and the progress taps, and the arm request) under DDS Security
# with the credentials deploy/security/make-credentials.sh made in DIR: each process authenticates
# as its own identity, may publish and read only what its permissions grant, and the data is
# encrypted. Before any process starts, deploy/security/check-credentials.sh verifies every signed
# file against the permissions CA and every certificate against the identity CA: a file altered
# after signing, a missing file or an expired certificate exits 2 naming the file and the reason.
# Cyclone's access control takes domain ids 0..230 only. See docs/security.md.
#
# --csv-topics has the monitor also stream every topic to topics/*.csv as it comes (the files
# `auv-tap export run.mcap --csv DIR` writes afterwards from the recording).
#
# --vehicles N (realtime, emulated plants) runs a fleet on the one domain: N controller+plant pairs
# with stack.vehicle_id 1..N, vehicle K's processes in DDS partition vehicle-K (stack.own_partition),
# and one monitor for all (in every vehicle's partition), which records each vehicle into
# DIR/vehicle-K/ (its run.mcap, config.yaml, metrics.json, and its processes' logs in logs/). The
# scenario may be a comma-separated list, taken in turn (vehicle K: entry (K-1) mod its length),
# so vehicles can fly different paths and faults; each vehicle with faults gets its own fault
# service. status and stop work as for one vehicle. Not with --secure, --respawn or --plant bridge.
#
# Exit status: 0 when every process ended well, 2 for a usage error or a configuration that did not
# validate (no process is started then), 1 when any process failed, 130 when stopped early.
set -uo pipefail
# Bash reads a script as it runs it, so an edit of this file (a git pull) under a running stack would change
# what the running launcher does next. The rest of the file is one compound command, read whole before any
# of it runs.
{

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/.." && pwd)
state_dir="${XDG_RUNTIME_DIR:-/tmp}/auv-stack-$(id -u)"
procs=(monitor faults controller plant)
quiet=0

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
log() { [ "$quiet" -eq 1 ] || printf '[launch] %s\n' "$*" >&2; }
die() {  # message [status, default 1]: one line on stderr, then exit
  printf '[launch] error: %s\n' "$1" >&2
  exit "${2:-1}"
}
usage_error() { die "$1 (see deploy/launch.sh --help)" 2; }

cmd=run
case "${1:-}" in
  run|status|stop) cmd=$1; shift ;;
  -h|--help) usage; exit 0 ;;
esac

scenario=fault1 mode=lockstep out="" duration="" domain="${AUV_DOMAIN:-}" controller="" allocation="" active=0 fdi=0
sensor_noise=""
plant=emulator bridge_config="" nav_replay="" arm=0 csv_topics=0 secure="" vehicles=0
progress_s=5
respawn="" respawn_delay=0.5 respawn_max=10
bin="${AUV_BIN:-$repo/build/bin}"
while [ $# -gt 0 ]; do
  opt=$1
  case "$opt" in
    -h|--help) usage; exit 0 ;;
    --out) ;;
    --scenario|--mode|--duration|--domain|--controller|--allocation|--bin|--progress|--active|--fdi|--sensor-noise|--quiet|\
    --respawn|--respawn-delay|--respawn-max|--plant|--bridge-config|--nav-replay|--arm|--csv-topics|--secure|--vehicles)
      [ "$cmd" = run ] || usage_error "$cmd takes only --out, not '$opt'" ;;
    *) usage_error "unknown argument '$opt'" ;;
  esac
  case "$opt" in
    --active) active=1; shift; continue ;;
    --fdi) fdi=1; shift; continue ;;
    --quiet) quiet=1; shift; continue ;;
    --arm) arm=1; shift; continue ;;
    --csv-topics) csv_topics=1; shift; continue ;;
  esac
  [ $# -ge 2 ] && [ -n "$2" ] || usage_error "$opt needs a value"
  case "$opt" in
    --scenario) scenario=$2 ;;
    --mode) mode=$2 ;;
    --out) out=$2 ;;
    --duration) duration=$2 ;;
    --domain) domain=$2 ;;
    --controller) controller=$2 ;;
    --allocation) allocation=$2 ;;
    --sensor-noise) sensor_noise=$2 ;;
    --bin) bin=$2 ;;
    --progress) progress_s=$2 ;;
    --respawn) respawn=$2 ;;
    --respawn-delay) respawn_delay=$2 ;;
    --respawn-max) respawn_max=$2 ;;
    --plant) plant=$2 ;;
    --bridge-config) bridge_config=$2 ;;
    --nav-replay) nav_replay=$2 ;;
    --secure) secure=$2 ;;
    --vehicles) vehicles=$2 ;;
  esac
  shift 2
done

alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }

# A pid alone does not name a process: once it ends, the kernel may give its pid to another. Each
# process is recorded with its start time (clock ticks after boot, /proc/PID/stat field 22), and a
# pid is ours only while the process holding it started at that time.
start_ticks() {  # pid: prints its start time, or fails when there is no such process
  local stat fields
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  read -ra fields <<< "${stat##*) }"   # field 2 (comm) may hold spaces and ')': skip past its last ')'
  [ -n "${fields[19]:-}" ] && echo "${fields[19]}"   # fields[0] is field 3
}
ours() {  # pid start: true while that pid is still the process started then
  [ -n "${1:-}" ] && [ -n "${2:-}" ] && [ "$(start_ticks "$1")" = "$2" ]
}

# ---- status / stop -----------------------------------------------------------------------------
if [ "$cmd" != run ]; then
  if [ -z "$out" ]; then
    [ -f "$state_dir/last" ] || die "no stack was started here (give --out DIR)"
    out=$(cat "$state_dir/last")
  fi
  pidfile="$out/stack.pids"
  [ -f "$pidfile" ] || die "$pidfile: no stack state (was it started with --out $out?)"
  describe() {  # pid start: running | not running | not running (pid reused)
    if ours "$1" "$2"; then echo running
    elif alive "$1"; then echo "not running (pid reused)"
    else echo "not running"; fi
  }
  if [ "$cmd" = status ]; then
    running=0
    while read -r name p st _; do
      state=$(describe "$p" "${st:-}")
      [ "$state" = running ] && running=$((running + 1))
      echo "$name $p $state"
    done < "$pidfile"
    echo "run folder: $out"
    [ "$running" -gt 0 ]; exit $?
  fi
  read -r _ lp lst _ < <(awk '$1=="launch"' "$pidfile")
  if ours "${lp:-}" "${lst:-}"; then
    kill -TERM "$lp"   # the launcher stops its processes in order and writes the folder
    for _ in $(seq 1 300); do ours "$lp" "$lst" || break; sleep 0.1; done
  fi
  signal_ours() {  # signal: sends it to every recorded process that is still ours
    while read -r name p st _; do ours "$p" "${st:-}" && kill "-$1" "$p" 2>/dev/null; done < "$pidfile"
  }
  signal_ours TERM
  for _ in $(seq 1 50); do
    left=0; while read -r name p st _; do ours "$p" "${st:-}" && left=1; done < "$pidfile"
    [ $left -eq 0 ] && break; sleep 0.1
  done
  while read -r name p st _; do
    state=$(describe "$p" "${st:-}")
    case "$state" in
      running) log "$name did not stop: killing it"; kill -KILL "$p" 2>/dev/null ;;
      "not running (pid reused)") log "$name $p: not running (pid reused): not signalled" ;;
    esac
  done < "$pidfile"
  log "stack in $out stopped"
  exit 0
fi

# ---- run ---------------------------------------------------------------------------------------
[ -n "$out" ] || usage_error "--out DIR is required"
case "$mode" in lockstep|realtime) ;; *) usage_error "--mode must be lockstep or realtime, not '$mode'" ;; esac
[ -z "$domain" ] && domain=$(( ($$ % 200) + 1 ))
case "$domain" in *[!0-9]*) usage_error "--domain must be a number in 0..232, not '$domain'" ;; esac
[ "$domain" -le 232 ] || usage_error "--domain must be a number in 0..232, not '$domain'"
[[ "$progress_s" =~ ^[0-9]*\.?[0-9]+$ ]] && awk "BEGIN { exit !($progress_s > 0) }" ||
  usage_error "--progress must be a number of seconds > 0, not '$progress_s'"
case "$plant" in
  emulator)
    [ -z "$bridge_config$nav_replay" ] && [ "$arm" -eq 0 ] ||
      usage_error "--bridge-config, --nav-replay and --arm go with --plant bridge" ;;
  bridge)
    [ "$mode" = realtime ] || usage_error "--plant bridge runs in real time: give --mode realtime"
    [ -n "$bridge_config" ] || usage_error "--plant bridge needs --bridge-config FILE"
    [ -z "$nav_replay" ] || [ -f "$nav_replay" ] || usage_error "--nav-replay: no such file '$nav_replay'"
    [ -z "$nav_replay" ] || nav_replay=$(cd "$(dirname "$nav_replay")" && pwd)/$(basename "$nav_replay")
    # The processes in the plant's place: the bridge, and the navigation source when there is one.
    procs=(monitor faults controller bridge)
    [ -n "$nav_replay" ] && procs+=(nav) ;;
  *) usage_error "--plant must be emulator or bridge, not '$plant'" ;;
esac
if [ "$vehicles" != 0 ]; then
  [[ "$vehicles" =~ ^[1-9][0-9]*$ ]] && [ "$vehicles" -le 100 ] ||
    usage_error "--vehicles must be a whole number in 1..100, not '$vehicles'"
  [ "$mode" = realtime ] || usage_error "--vehicles runs in real time: give --mode realtime"
  [ "$plant" = emulator ] || usage_error "--vehicles runs emulated plants only, not --plant $plant"
  [ -z "$secure" ] || usage_error "--vehicles does not take --secure (credentials are per vehicle)"
  [ -z "$respawn" ] || usage_error "--vehicles does not take --respawn"
fi
declare -A respawns=()
IFS=, read -ra _names <<< "$respawn"
for n in "${_names[@]}"; do
  case " ${procs[*]} " in *" $n "*) respawns[$n]=1 ;; *) usage_error "--respawn takes names among ${procs[*]}, not '$n'" ;; esac
done
[[ "$respawn_delay" =~ ^[0-9]*\.?[0-9]+$ ]] && awk "BEGIN { exit !($respawn_delay > 0 && $respawn_delay <= 60) }" ||
  usage_error "--respawn-delay must be a number of seconds in (0, 60], not '$respawn_delay'"
[[ "$respawn_max" =~ ^[0-9]+$ ]] && [ "$respawn_max" -ge 1 ] ||
  usage_error "--respawn-max must be a whole number >= 1, not '$respawn_max'"
if [ -n "$secure" ]; then
  [ -d "$secure" ] || usage_error "--secure: no such credentials folder '$secure'"
  secure=$(cd "$secure" && pwd)
  # The one secured-domain limit (make-credentials.sh writes it into every grant).
  max_secure=$(sed -n 's/^kMaxSecureDomain=\([0-9]*\).*/\1/p' "$repo/deploy/security/make-credentials.sh")
  [ "$domain" -le "${max_secure:-230}" ] ||
    usage_error "--secure: DDS Security takes domain ids 0..${max_secure:-230} only, not $domain"
fi
needed=(auv-sim auv-monitor auv-faults auv-controller auv-tap)
if [ "$plant" = bridge ]; then needed+=(auv-bridge auv-nav); else needed+=(auv-plant); fi
for b in "${needed[@]}"; do
  [ -x "$bin/$b" ] || die "$bin/$b not found: build first (cmake --build build) or pass --bin DIR" 1
done
if [ "$plant" = bridge ]; then
  # The bridge's configuration (and its calibration) validates before anything starts.
  why=$("$bin/auv-bridge" check --bridge-config "$bridge_config" 2>&1 >/dev/null); r=$?
  if [ "$r" -ne 0 ]; then
    why=$(tail -n 1 <<< "$why" | sed -E 's/^(\[[^]]*\] ){3}//')
    [ "$r" -eq 2 ] || r=1
    die "${why:-auv-bridge check failed (status $r)}; no process was started" "$r"
  fi
  bridge_config=$(cd "$(dirname "$bridge_config")" && pwd)/$(basename "$bridge_config")
fi

if [ -n "$secure" ]; then
  # Every credential this stack will use, checked before anything starts (a process that meets a
  # bad one only says its participant was refused). The tap watches progress; bridge also arms.
  ids=("${procs[@]}" tap)
  why=$("$repo/deploy/security/check-credentials.sh" "$secure" "${ids[@]}" 2>&1 >/dev/null) ||
    die "--secure: ${why#check-credentials: }; no process was started" 2
  log "DDS Security: credentials in $secure verified (${ids[*]})"
fi
secure_opt=()
[ -z "$secure" ] || secure_opt=(--secure "$secure")
mkdir -p "$out/logs" || die "cannot create $out/logs"
out=$(cd "$out" && pwd)
if [ -f "$out/stack.pids" ]; then
  while read -r name p st _; do
    ours "$p" "${st:-}" && die "a stack is already running in $out ($name, pid $p)"
  done < "$out/stack.pids"
fi
# A run folder is never recorded over: an earlier run's files stay as they are.
for f in run.mcap topics metrics.json timeseries.csv; do
  [ -e "$out/$f" ] && die "$out already holds a run ($f): give another --out or remove it; no process was started" 2
done

# One configuration for every process: validated and resolved before anything starts.
resolve_config() {  # scenario file log: auv-sim check --write file; sets summary, dies (no process started) on error
  local check_args=(check --scenario "$1" --write "$2") r why
  [ -n "$duration" ] && check_args+=(--duration "$duration")
  [ -n "$controller" ] && check_args+=(--controller "$controller")
  [ -n "$allocation" ] && check_args+=(--allocation "$allocation")
  [ "$active" -eq 1 ] && check_args+=(--active)
  [ "$fdi" -eq 1 ] && check_args+=(--fdi)
  [ -n "$sensor_noise" ] && check_args+=(--sensor-noise "$sensor_noise")
  summary=$("$bin/auv-sim" "${check_args[@]}" 2> "$3"); r=$?
  if [ "$r" -ne 0 ]; then
    # auv-sim says what is wrong in one line (file, key, reason; or the usage error): pass it on.
    [ "$(wc -l < "$3")" -gt 1 ] && head -n -1 "$3" >&2
    why=$(tail -n 1 "$3" | sed -E 's/^(\[[^]]*\] ){3}//')   # no log stamp, name, level
    [ "$r" -eq 2 ] || r=1
    die "${why:-auv-sim check failed (status $r)}; no process was started" "$r"
  fi
}
fleet_args=()
declare -A logfile=()   # a process's log when not logs/NAME.log (a fleet's vehicles log in their folders)
if [ "$vehicles" -gt 0 ]; then
  # A fleet: vehicle K's configuration is entry (K-1) mod M of the scenario list, with stack.vehicle_id K.
  IFS=, read -ra fleet_scenarios <<< "$scenario"
  [ "${#fleet_scenarios[@]}" -ge 1 ] || usage_error "--scenario needs a value"
  procs=(monitor)
  fleet_args=()
  for k in $(seq 1 "$vehicles"); do
    vdir="$out/vehicle-$k"
    mkdir -p "$vdir/logs" || die "cannot create $vdir/logs"
    for f in run.mcap metrics.json; do
      [ -e "$vdir/$f" ] && die "$vdir already holds a run ($f): give another --out or remove it; no process was started" 2
    done
    vs=${fleet_scenarios[$(( (k - 1) % ${#fleet_scenarios[@]} ))]}
    resolve_config "$vs" "$vdir/stack-config.yaml" "$vdir/logs/config-check.log"
    [ "$(grep -c '^  vehicle_id: ' "$vdir/stack-config.yaml")" -eq 1 ] ||
      die "$vdir/stack-config.yaml: no single stack.vehicle_id line to set; no process was started"
    # Vehicle K in DDS partition vehicle-K: no other vehicle's reader matches its writers, so over unicast
    # no other vehicle's process is sent its samples (at N = 16 that took a fleet from 2.6 cores to 1.3).
    [ "$(grep -c '^  own_partition: ' "$vdir/stack-config.yaml")" -eq 1 ] ||
      die "$vdir/stack-config.yaml: no single stack.own_partition line to set; no process was started"
    sed -i -e "s/^  vehicle_id: .*/  vehicle_id: $k/" -e "s/^  own_partition: .*/  own_partition: true/" \
      "$vdir/stack-config.yaml"
    resolve_config "$vdir/stack-config.yaml" "$vdir/stack-config.yaml" "$vdir/logs/config-check.log"
    vfaults=$(sed -n 's/.* faults=\([0-9]*\).*/\1/p' <<< "$summary")
    [ "$k" -eq 1 ] && first_summary=$summary
    log "vehicle $k: $vs, $vfaults fault(s), run folder $vdir"
    vcommon=(--scenario "$vdir/stack-config.yaml" --domain "$domain")
    declare -a "controller${k}_cmd=()" "plant${k}_cmd=()" "faults${k}_cmd=()"
    declare -n _c="controller${k}_cmd" _p="plant${k}_cmd" _f="faults${k}_cmd"
    _c=("$bin/auv-controller" "${vcommon[@]}" --mode "$mode")
    # Its own partition (stack.own_partition): the plant's 2 state readers are its controller and the monitor.
    _p=("$bin/auv-plant" "${vcommon[@]}" --mode "$mode" --expect-readers 2)
    # A fault service only where the scenario has faults: every process is a participant on the domain.
    if [ "${vfaults:-0}" -gt 0 ]; then
      _p+=(--expect-faults)
      _f=("$bin/auv-faults" "${vcommon[@]}")
      procs+=("faults$k"); logfile[faults$k]="$vdir/logs/faults.log"
    fi
    unset -n _c _p _f
    procs+=("controller$k" "plant$k")
    logfile[controller$k]="$vdir/logs/controller.log"
    logfile[plant$k]="$vdir/logs/plant.log"
    [ "$k" -eq 1 ] || fleet_args+=(--fleet-vehicle "$vdir/stack-config.yaml" "$vdir")
  done
  summary="$first_summary"
  config="$out/vehicle-1/stack-config.yaml"
  # Unicast discovery probes a port per participant index: a fleet needs an index per process
  # (and the progress taps), beyond the 30 of deploy/cyclonedds-loopback.xml.
  max_index=$(( ${#procs[@]} + 8 ))
  [ $(( 7400 + 250 * domain + 11 + 2 * max_index )) -le 65535 ] ||
    usage_error "--vehicles $vehicles needs $max_index participant indices: domain $domain has no ports for them (take a lower --domain)"
  dds_base=${CYCLONEDDS_URI:-file://$repo/deploy/cyclonedds-loopback.xml}
  export CYCLONEDDS_URI="$dds_base,<CycloneDDS><Domain Id=\"any\"><Discovery><MaxAutoParticipantIndex>$max_index</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>"
else
config="$out/stack-config.yaml"
resolve_config "$scenario" "$config" "$out/logs/config-check.log"
fi
# A tap reads where the stack writes: in its partitions (stack.own_partition; a fleet: every vehicle's).
tap_opt=("${secure_opt[@]}")
if [ "$vehicles" -gt 0 ]; then
  tap_opt+=(--partition 'vehicle-*')
elif grep -qx '  own_partition: true' "$config"; then
  tap_opt+=(--partition "vehicle-$(sed -n 's/^  vehicle_id: //p' "$config" | head -n 1)")
fi
nfaults=$(sed -n 's/.* faults=\([0-9]*\).*/\1/p' <<< "$summary")
# Faults are the emulator's: in front of a bridge the fault service runs only when the scenario has some.
if [ "$plant" = bridge ] && [ "${nfaults:-0}" -eq 0 ]; then
  kept=(); for n in "${procs[@]}"; do [ "$n" = faults ] || kept+=("$n"); done; procs=("${kept[@]}")
fi
# The process whose clean end ends the run: it owns the run's time.
time_owner=plant
[ "$plant" = bridge ] && { if [ -n "$nav_replay" ]; then time_owner=nav; else time_owner=bridge; fi; }
sim_duration=$(sed -n 's/.* duration_s=\([^ ]*\).*/\1/p' <<< "$summary")
log "$summary; mode $mode, domain $domain, run folder $out"
[ "$plant" = bridge ] && log "bridge in the plant's place: $bridge_config${nav_replay:+, navigation replayed from $nav_replay}"
watch_opt=""; [ "${#tap_opt[@]}" -eq 0 ] || watch_opt=$(printf ' %q' "${tap_opt[@]}")
log "watch it: $bin/auv-tap echo health --domain $domain$watch_opt   (stop it: deploy/launch.sh stop --out $out)"

declare -A pid rc started restarts delay timer
echo "launch $$ $(start_ticks $$)" > "$out/stack.pids"
mkdir -p "$state_dir" && echo "$out" > "$state_dir/last"

write_pids() {  # stack.pids: the launcher, then each process's current pid and start time
  local n tmp="$out/stack.pids.tmp"
  echo "launch $$ $(start_ticks $$)" > "$tmp"
  for n in "${procs[@]}"; do
    [ -n "${pid[$n]:-}" ] && echo "$n ${pid[$n]} ${started[$n]:-}" >> "$tmp"
  done
  mv -f "$tmp" "$out/stack.pids"
}

common=(--scenario "$config" --domain "$domain")
common+=("${secure_opt[@]}")
monitor_out=$out
[ "$vehicles" -eq 0 ] || monitor_out="$out/vehicle-1"   # one monitor for a fleet: vehicle 1, then fleet_args
monitor_cmd=("$bin/auv-monitor" "${common[@]}" --mode "$mode" --out "$monitor_out" "${fleet_args[@]}")
[ "$csv_topics" -eq 0 ] || monitor_cmd+=(--csv-topics)
faults_cmd=("$bin/auv-faults" "${common[@]}")
controller_cmd=("$bin/auv-controller" "${common[@]}" --mode "$mode")
plant_cmd=("$bin/auv-plant" "${common[@]}" --mode "$mode" --expect-readers 2)
[ "${nfaults:-0}" -gt 0 ] && plant_cmd+=(--expect-faults)
# The bridge waits for the recorder so its first transitions are recorded; it runs until stopped
# unless it owns the run's time.
bridge_cmd=("$bin/auv-bridge" "${common[@]}" run --bridge-config "$bridge_config" --expect-readers 1)
[ "$time_owner" = bridge ] && [ -n "$duration" ] && bridge_cmd+=(--duration "$duration")
nav_cmd=("$bin/auv-nav" "${common[@]}" replay "$nav_replay" --expect-readers 2)

# Which executables ran: the same file (path and hash) is what "the very same controller" means.
for n in "${procs[@]}"; do
  declare -n _argv="${n}_cmd"
  printf '%s %s %s %s\n' "$n" "${_argv[0]}" "$(sha256sum < "${_argv[0]}" | cut -d' ' -f1)" "$(stat -c %s "${_argv[0]}")"
  unset -n _argv
done > "$out/binaries.txt"

start() {  # name: starts its command (a restart appends to its log, under a marked line)
  local name=$1
  local -n argv="${name}_cmd"
  local logf=${logfile[$name]:-$out/logs/$name.log}
  if [ -n "${restarts[$name]:-}" ]; then
    printf '\n==== %s restart %s at %s ====\n' "$name" "${restarts[$name]}" "$(date -u +%FT%T.%3NZ)" >> "$logf"
    "${argv[@]}" >> "$logf" 2>&1 &
  else
    "${argv[@]}" > "$logf" 2>&1 &
  fi
  pid[$name]=$!
  # The recorder is the one process with no deadline: it yields the CPU to the loop (nice 10), whose
  # timeouts are counted in milliseconds on a two-core machine.
  [ "$name" = monitor ] && renice -n 10 -p "${pid[$name]}" > /dev/null 2>&1
  started[$name]=$(start_ticks "${pid[$name]}")
  since[$name]=$SECONDS
  write_pids
}
declare -A since
for n in "${procs[@]}"; do start "$n"; done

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

# Progress from what the stack publishes anyway: the latest ControllerStatus (simulated time) and
# HealthStatus (alarms), each read by a short-lived auv-tap. The real-time factor is the simulated
# time gained since the last report over the wall time it took.
progress_loop() {
  local taps=() tmp t a msg now t_prev=0 w_prev rtf
  tmp=$(mktemp -d) || return 0
  trap 'kill "${taps[@]}" 2>/dev/null; rm -rf "$tmp"; exit 0' TERM
  w_prev=$(date +%s.%N)
  while true; do
    sleep "$progress_s" & taps=($!); wait "${taps[@]}"
    kill -0 $$ 2>/dev/null || exit 0   # $$ is the launcher's pid: never outlive it (even a SIGKILL)
    "$bin/auv-tap" echo controller_status --count 1 --duration 2 --domain "$domain" "${tap_opt[@]}" > "$tmp/c" 2>/dev/null &
    taps=($!)
    "$bin/auv-tap" echo health --count 1 --duration 2 --domain "$domain" "${tap_opt[@]}" > "$tmp/h" 2>/dev/null &
    taps+=($!)
    wait "${taps[@]}"
    now=$(date +%s.%N)
    t=$(grep -oE '(^| )(t|sim_time)=[-+0-9.eE]+' "$tmp/c" | head -n 1 | cut -d= -f2)
    a=$(grep -oE 'alarms=[^ ]+' "$tmp/h" | head -n 1 | cut -d= -f2)
    msg=$(grep -oE 'msg="[^"]*"' "$tmp/h" | head -n 1 | sed -E 's/^msg="(.*)"$/(\1)/')
    case "$a" in
      "") a="unknown (no HealthStatus yet)" ;;
      0|0x0|*"[]") a=none ;;
      *\[*\]) a=${a#*\[}; a="${a%\]} $msg" ;;
      *) a="$a $msg" ;;
    esac
    if [ -n "$t" ]; then
      rtf=$(awk -v t="$t" -v tp="$t_prev" -v w="$now" -v wp="$w_prev" 'BEGIN { printf "%.1f", (t - tp) / (w - wp) }')
      log "t = $(awk -v t="$t" 'BEGIN { printf "%.1f", t }') / $sim_duration s simulated, ${rtf}x real time, alarms: $a"
      t_prev=$t w_prev=$now
    else
      log "no ControllerStatus yet (starting), alarms: $a"
    fi
  done
}
progress_pid=""
[ "$quiet" -eq 1 ] || { progress_loop & progress_pid=$!; }

interrupted=0
on_signal() { interrupted=1; log "interrupted: stopping the stack"; }
trap on_signal INT TERM
if [ "$arm" -eq 1 ]; then
  # Armed only on this explicit request, once the bridge listens (never by a command).
  vehicle=$(sed -n 's/^ *vehicle_id: *\([0-9]*\).*/\1/p' "$config" | head -n 1)
  if "$bin/auv-bridge" arm --vehicle "${vehicle:-1}" --scenario "$config" --domain "$domain" --requester launch.sh \
       --timeout 30 "${secure_opt[@]}" >> "$out/logs/arm.log" 2>&1; then
    log "bridge armed (vehicle ${vehicle:-1})"
  else
    printf '[launch] error: the bridge did not arm: see %s\n' "$out/logs/arm.log" >&2
    arm_failed=1
    interrupted=1
  fi
fi

# The plant (or the navigation replay, or the bridge: $time_owner) owns the run's time: the run ends when it ends well (or on Ctrl-C, or when a process
# ends and is not to be restarted). A process to restart waits out its back-off on a timer (a
# sleep process), so the launcher still answers signals and other exits meanwhile.
name_of() { local n; for n in "${procs[@]}"; do [ "${pid[$n]:-}" = "$1" ] && echo "$n"; done; }
timer_of() { local n; for n in "${!timer[@]}"; do [ "${timer[$n]}" = "$1" ] && echo "$n"; done; }
respawned=0
while [ $interrupted -eq 0 ]; do
  done_pid=""
  waitees=()
  for n in "${procs[@]}"; do [ -n "${pid[$n]:-}" ] && [ -z "${rc[$n]:-}" ] && waitees+=("${pid[$n]}"); done
  waitees+=("${timer[@]}")
  wait -n -p done_pid "${waitees[@]}"; r=$?
  [ -n "${done_pid:-}" ] || continue       # a trapped signal woke us
  name=$(timer_of "$done_pid")
  if [ -n "$name" ]; then                  # a back-off ended: start it again
    unset "timer[$name]"
    log "$name restarted (restart ${restarts[$name]} of at most $respawn_max)"
    start "$name"
    continue
  fi
  name=$(name_of "$done_pid")
  [ -n "$name" ] || continue
  ran=$((SECONDS - ${since[$name]}))
  if [ "$r" -ne 0 ] && [ -n "${respawns[$name]:-}" ] && [ "${restarts[$name]:-0}" -lt "$respawn_max" ]; then
    restarts[$name]=$(( ${restarts[$name]:-0} + 1 ))
    # Back-off: the initial delay after a run of 10 s or more, else twice the last one, at most 8 s.
    if [ "$ran" -ge 10 ] || [ -z "${delay[$name]:-}" ]; then delay[$name]=$respawn_delay
    else delay[$name]=$(awk -v d="${delay[$name]}" 'BEGIN { d *= 2; print (d > 8 ? 8 : d) }'); fi
    log "$name ended (status $r) after ${ran} s: restarting it in ${delay[$name]} s; the other processes keep running"
    unset "pid[$name]"
    write_pids
    sleep "${delay[$name]}" & timer[$name]=$!
    respawned=1
    continue
  fi
  rc[$name]=$r
  [ "$name" = "$time_owner" ] && [ "$r" -eq 0 ] && break
  # A fleet's time is its plants': the run ends when every one has ended well.
  if [ "$vehicles" -gt 0 ] && [[ "$name" == plant* ]] && [ "$r" -eq 0 ]; then
    left=0; for n in "${procs[@]}"; do [[ "$n" == plant* ]] && [ -z "${rc[$n]:-}" ] && left=$((left + 1)); done
    [ "$left" -eq 0 ] && break
    continue
  fi
  if [ -n "${respawns[$name]:-}" ] && [ "$r" -ne 0 ]; then
    log "$name ended (status $r) after $respawn_max restarts: stopping the stack"
  else
    log "$name exited early (status $r): stopping the stack"
  fi
  interrupted=1
done
for n in "${!timer[@]}"; do kill "${timer[$n]}" 2>/dev/null; done
if [ -n "$progress_pid" ]; then kill "$progress_pid" 2>/dev/null; wait "$progress_pid" 2>/dev/null; fi

stop_one "$time_owner"
for n in plant nav bridge; do [ -n "${pid[$n]:-}" ] && stop_one "$n"; done
stop_each() {  # prefix: stop_one on every fleet process of that kind (controller3, …), all signalled first
  local n
  for n in "${procs[@]}"; do [[ "$n" =~ ^$1[0-9]+$ ]] && [ -z "${rc[$n]:-}" ] && kill -TERM "${pid[$n]}" 2>/dev/null; done
  for n in "${procs[@]}"; do [[ "$n" =~ ^$1[0-9]+$ ]] && stop_one "$n"; done
}
[ "$vehicles" -eq 0 ] || stop_each plant
stop_one monitor       # writes timeseries.csv and metrics.json from what it recorded
stop_one controller
stop_one faults
[ "$vehicles" -eq 0 ] || { stop_each controller; stop_each faults; }
trap - INT TERM

status=0
[ "${arm_failed:-0}" -eq 1 ] && status=1
for name in "${procs[@]}"; do
  r=${rc[$name]:-0}
  if [ "$r" -ne 0 ]; then
    printf '[launch] %s failed (status %s): see %s\n' "$name" "$r" "${logfile[$name]:-$out/logs/$name.log}" >&2
    status=1
  fi
done
# A restarted monitor writes its figures into its own segment folder: the last one has the latest.
metrics="$out/metrics.json"
if [ -n "${restarts[monitor]:-}" ]; then
  for d in $(ls -d "$out" "$out"/segment-* 2>/dev/null | sort -V); do
    [ -s "$d/metrics.json" ] && metrics="$d/metrics.json"
  done
fi
[ "$vehicles" -eq 0 ] || metrics="$out/vehicle-1/metrics.json"
for k in $(seq 2 "$vehicles"); do
  [ -s "$out/vehicle-$k/metrics.json" ] || { printf '[launch] no vehicle-%s/metrics.json was written\n' "$k" >&2; status=1; }
done
if [ ! -s "$metrics" ]; then
  printf '[launch] no %s was written\n' "${metrics#"$out/"}" >&2
  status=1
fi
if [ "$respawned" -eq 1 ]; then
  summary_r=""
  for n in "${procs[@]}"; do [ -n "${restarts[$n]:-}" ] && summary_r+=" $n ${restarts[$n]},"; done
  log "restarts:${summary_r%,} (see the marked lines in their logs)"
fi
[ $interrupted -eq 1 ] && [ $status -eq 0 ] && status=130
if [ $status -eq 0 ]; then
  log "all processes ended cleanly"
  [ "$quiet" -eq 1 ] ||
    grep -E '"(settle_time_s|hold_until_s|recovery_time_s|rms_position_error_m)"' "$metrics" | sed 's/^ */[launch]   /' >&2
fi
if [ "$vehicles" -eq 0 ]; then
  log "logs: $out/logs/{$(IFS=,; echo "${procs[*]}")}.log"
else
  log "logs: $out/logs/monitor.log, $out/vehicle-{1..$vehicles}/logs/; run folders $out/vehicle-{1..$vehicles}"
fi
echo "run folder: $out"
exit $status
}
