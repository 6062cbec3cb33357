#!/usr/bin/env bash
# install.sh WORK_DIR: makes sure node and npm exist and the pinned reference Foxglove client
# (@foxglove/ws-protocol 0.8.0 and ws 8.23.2, package-lock.json beside this file) is installed in
# WORK_DIR/node_modules with `npm ci`, unless that exact lock is installed there already (idempotent).
# Exit 0: installed; 77: skip (node/npm missing, or the npm registry unreachable); 1: npm failed
# although the registry answers; 2: usage.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: install.sh WORK_DIR" >&2; exit 2; }
work=$1
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not found (the Foxglove peer test needs Node.js)"; exit 77; }
done
mkdir -p "$work"
if ! cmp -s "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"; then
  cp "$here/package.json" "$here/package-lock.json" "$work/"
  if ! timeout 300 npm ci --prefix "$work" --no-audit --no-fund --loglevel=error >"$work/npm.log" 2>&1; then
    if ! timeout 30 npm ping >/dev/null 2>&1; then
      echo "SKIP: the npm registry is unreachable, @foxglove/ws-protocol cannot be installed (log: $work/npm.log)"
      exit 77
    fi
    echo "npm ci failed although the registry answers:" >&2
    tail -n 20 "$work/npm.log" >&2
    exit 1
  fi
  cp "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"
fi
