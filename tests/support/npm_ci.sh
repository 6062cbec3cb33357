#!/usr/bin/env bash
# npm_ci.sh LOCK_DIR WORK_DIR WHAT: the one install of a test's pinned npm peer. Makes sure node and
# npm exist and installs LOCK_DIR's package.json + package-lock.json into WORK_DIR/node_modules with
# `npm ci`, unless that exact lock is installed there already (idempotent). WHAT names the peer in
# messages. Exit 0: installed; 77: skip (node or npm missing); 1: npm failed (an unreachable
# registry included: with node and npm present the test must run, never pass silently); 2: usage.
set -uo pipefail
[ $# -eq 3 ] || { echo "usage: npm_ci.sh LOCK_DIR WORK_DIR WHAT" >&2; exit 2; }
lock_dir=$1 work=$2 what=$3
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not found ($what needs Node.js)"; exit 77; }
done
mkdir -p "$work"
cmp -s "$lock_dir/package-lock.json" "$work/node_modules/.auv-installed-lock" && exit 0
cp "$lock_dir/package.json" "$lock_dir/package-lock.json" "$work/"
if ! timeout 300 npm ci --prefix "$work" --no-audit --no-fund --loglevel=error >"$work/npm.log" 2>&1; then
  if timeout 30 npm ping >/dev/null 2>&1; then
    echo "npm ci of $what failed although the registry answers (log: $work/npm.log):" >&2
  else
    echo "npm ci of $what failed: the npm registry is unreachable (log: $work/npm.log):" >&2
  fi
  tail -n 20 "$work/npm.log" >&2
  exit 1
fi
cp "$lock_dir/package-lock.json" "$work/node_modules/.auv-installed-lock"
