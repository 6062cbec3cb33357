#!/usr/bin/env bash
# Installs the pinned @mcap packages (package-lock.json beside this file) into DIR/node_modules with
# `npm ci`, unless that exact lock is installed there already (idempotent).
#   install.sh DIR
# Exit 0: installed; 77: node or npm missing (the peer test is skipped); 1: npm failed.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: install.sh DIR" >&2; exit 2; }
work=$1
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not found (the MCAP peer needs Node.js)"; exit 77; }
done
mkdir -p "$work"
if cmp -s "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"; then exit 0; fi
cp "$here/package.json" "$here/package-lock.json" "$work/"
if ! timeout 300 npm ci --prefix "$work" --no-audit --no-fund --loglevel=error >"$work/npm.log" 2>&1; then
  echo "install.sh: npm ci of the @mcap packages failed (log: $work/npm.log):" >&2
  tail -n 20 "$work/npm.log" >&2
  exit 1
fi
cp "$here/package-lock.json" "$work/node_modules/.auv-installed-lock"
