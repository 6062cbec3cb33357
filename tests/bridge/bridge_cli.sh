#!/usr/bin/env bash
# Usage and input errors of auv-bridge, auv-nav and launch.sh --plant bridge: one line, exit 2,
# nothing started. No DDS traffic (every case stops before a participant is created).
#   bridge_cli.sh BIN_DIR REPO WORK_DIR
set -uo pipefail
bin=$1 repo=$2 work=$3
launch="$repo/deploy/launch.sh"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf "$work"; mkdir -p "$work"
passed=0 failed=0
expect() {  # status pattern description command...: exits with status and says pattern on stderr
  local want=$1 pattern=$2 what=$3; shift 3
  "$@" > "$work/out" 2> "$work/err"; local r=$?
  if [ "$r" -eq "$want" ] && { [ -z "$pattern" ] || grep -q -- "$pattern" "$work/err"; }; then passed=$((passed + 1)); echo "PASS $what"
  else failed=$((failed + 1)); echo "FAIL $what (status $r)"; cat "$work/err"; fi
}
printf 't,x,y,z,phi,theta,psi,u,v,w,p,q,r\n0,0,0,0,0,0,0,0,0,0,0,0,0\n' > "$work/track.csv"
printf 't,x,y\n0,1,2\n' > "$work/bad_track.csv"
expect 0 "" "auv-bridge --help" "$bin/auv-bridge" --help
expect 0 "" "auv-nav --help" "$bin/auv-nav" --help
expect 2 "usage error" "auv-bridge needs a subcommand" "$bin/auv-bridge"
expect 2 "bridge-config is required" "auv-bridge run needs --bridge-config" "$bin/auv-bridge" run
expect 2 "vehicle is required" "auv-bridge arm needs --vehicle" "$bin/auv-bridge" arm
expect 2 "timeout" "auv-bridge disarm --timeout nan is refused" "$bin/auv-bridge" disarm --vehicle 1 --timeout nan
expect 2 "device.silent: unknown key" "auv-bridge check names the file, key and reason" \
  "$bin/auv-bridge" check --bridge-config "$here/bad_bridge.yaml"
expect 2 "device.silent: unknown key" "auv-bridge run refuses the same config before DDS" \
  "$bin/auv-bridge" run --bridge-config "$here/bad_bridge.yaml" --scenario healthy
expect 0 "" "auv-bridge check accepts the shipped mock config" \
  "$bin/auv-bridge" check --bridge-config "$repo/bridge/config/mock.yaml"
expect 2 "File does not exist" "auv-nav replay needs an existing file" "$bin/auv-nav" replay "$work/none.csv"
expect 2 "no column 'z'" "auv-nav replay refuses a track without its columns (file, line)" \
  "$bin/auv-nav" replay "$work/bad_track.csv" --scenario healthy
expect 2 "needs --bridge-config" "launch.sh --plant bridge needs --bridge-config" \
  "$launch" --plant bridge --mode realtime --out "$work/l1" --bin "$bin"
expect 2 "give --mode realtime" "launch.sh --plant bridge refuses lockstep" \
  "$launch" --plant bridge --mode lockstep --bridge-config "$repo/bridge/config/mock.yaml" --out "$work/l2" --bin "$bin"
expect 2 "go with --plant bridge" "launch.sh --arm needs --plant bridge" "$launch" --arm --out "$work/l3" --bin "$bin"
expect 2 "no such file" "launch.sh --nav-replay needs a file" \
  "$launch" --plant bridge --mode realtime --bridge-config "$repo/bridge/config/mock.yaml" --nav-replay "$work/none.csv" \
    --out "$work/l4" --bin "$bin"
expect 2 "must be emulator or bridge" "launch.sh --plant takes emulator or bridge" \
  "$launch" --plant hardware --out "$work/l5" --bin "$bin"
expect 2 "device.silent: unknown key" "launch.sh --plant bridge validates the bridge config first" \
  "$launch" --plant bridge --mode realtime --bridge-config "$here/bad_bridge.yaml" --out "$work/l6" --bin "$bin"
for d in l1 l2 l3 l4 l5 l6; do
  if [ -e "$work/$d/logs/controller.log" ]; then failed=$((failed + 1)); echo "FAIL $d: a process was started"; fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
