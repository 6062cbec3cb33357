#!/usr/bin/env bash
# MAVLink against an independent implementation (ctest: bridge_mavlink_peer, label bridge).
#   run_peer.sh VECTORS_EXE CALIBRATION.yaml WORK_DIR
# Installs the pinned node-mavlink (package-lock.json beside this script) into WORK_DIR with
# `npm ci`, unless that exact lock is installed there already; our encoder writes frames, the peer
# decodes and checks them and encodes frames, our decoder checks those.
# Exit 0: passed; 1: a check failed; 77: skipped (no node/npm, or the npm registry unreachable).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 3 ] || { echo "usage: run_peer.sh VECTORS_EXE CALIBRATION.yaml WORK_DIR" >&2; exit 2; }
vectors=$1 calibration=$2 work=$3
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
"$vectors" write "$work/ours.bin" "$work/vectors.json" "$calibration"
NODE_PATH="$work/node_modules" node "$here/peer.js" "$work/ours.bin" "$work/vectors.json" "$work/theirs.bin"
"$vectors" check "$work/theirs.bin"
