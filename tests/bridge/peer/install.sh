# Sourced by the peer tests (run_peer.sh, run_autopilot.sh): `install_peer WORK_DIR` makes sure node
# and npm exist and the pinned node-mavlink (package-lock.json beside this file) is installed in
# WORK_DIR/node_modules with `npm ci`, unless that exact lock is installed there already.
# Exits the calling script with 77 (skip) when node/npm are missing, and with 1 when npm fails
# (tests/support/npm_ci.sh).
install_peer() {
  local here status=0
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
  "$here/../../support/npm_ci.sh" "$here" "$1" "the MAVLink peer" || status=$?
  [ "$status" -eq 0 ] || exit "$status"
}
