#!/usr/bin/env bash
# ctest dashboard_fake_server (label browser): the dashboard in headless Chromium against a fake
# auv-live (run_fake_server.mjs has the steps).
#   run_fake_server.sh DASHBOARD_DIR WORK_DIR
# Exit 0: passed; 1: a check failed (or the pinned packages could not be installed); 77: skipped
# (no node/npm, or no Chromium).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 2 ] || { echo "usage: run_fake_server.sh DASHBOARD_DIR WORK_DIR" >&2; exit 2; }
dashboard=$1 work=$2
[ -x /usr/lib/chromium/chromium ] || { echo "SKIP: /usr/lib/chromium/chromium not found (apt-get install chromium)"; exit 77; }
"$here/install.sh" "$work"
NODE_PATH="$work/node_modules" exec node "$here/run_fake_server.mjs" "$dashboard" "$work"
