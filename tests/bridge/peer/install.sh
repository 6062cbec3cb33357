# Sourced by the peer tests (run_peer.sh, run_autopilot.sh): `install_peer WORK_DIR` makes sure node
# and npm exist and the pinned node-mavlink (package-lock.json beside this file) is installed in
# WORK_DIR/node_modules with `npm ci`, unless that exact lock is installed there already.
# Exits the calling script with 77 (skip) when node/npm are missing or the npm registry cannot be
# reached, and with 1 when npm fails although the registry answers.
install_peer() {
  local here work=$1
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
  for tool in node npm; do
    command -v "$tool" >/dev/null || { echo "SKIP: $tool not found (the MAVLink peer needs Node.js)"; exit 77; }
  done
  mkdir -p "$work"
  if ! cmp -s "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"; then
    cp "$here/package.json" "$here/package-lock.json" "$work/"
    if ! timeout 300 npm ci --prefix "$work" --no-audit --no-fund --loglevel=error >"$work/npm.log" 2>&1; then
      if ! timeout 30 npm ping >/dev/null 2>&1; then
        echo "SKIP: the npm registry is unreachable, node-mavlink cannot be installed (log: $work/npm.log)"
        exit 77
      fi
      echo "npm ci failed although the registry answers:" >&2
      tail -n 20 "$work/npm.log" >&2
      exit 1
    fi
    cp "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"
  fi
}
