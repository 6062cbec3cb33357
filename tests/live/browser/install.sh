#!/usr/bin/env bash
# Installs the dashboard browser test's pinned npm packages (package-lock.json beside this file:
# playwright-core 1.66.0, @foxglove/ws-protocol 0.8.0, ws 8.23.2) into DIR/node_modules with
# `npm ci`, unless that exact lock is installed there already (idempotent).
#   install.sh DIR
# Then: NODE_PATH=DIR/node_modules node dashboard_check.mjs … (or fake_server.mjs …).
# Exit 0: installed; 77: skipped (node or npm missing); 1: npm failed (the registry unreachable
# included); 2: usage.
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: install.sh DIR" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work=$1
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not found (the dashboard's browser test needs Node.js)"; exit 77; }
done
mkdir -p "$work"
if cmp -s "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"; then
  exit 0
fi
cp "$here/package.json" "$here/package-lock.json" "$work/"
if ! timeout 300 npm ci --prefix "$work" --no-audit --no-fund --loglevel=error >"$work/npm.log" 2>&1; then
  # Not a skip: with node and npm present the test must run (an unreachable registry is a failure).
  if timeout 30 npm ping >/dev/null 2>&1; then
    echo "npm ci failed although the registry answers:" >&2
  else
    echo "npm ci failed: the npm registry is unreachable:" >&2
  fi
  tail -n 20 "$work/npm.log" >&2
  exit 1
fi
cp "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"
