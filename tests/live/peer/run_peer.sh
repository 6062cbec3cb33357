#!/usr/bin/env bash
# The server against the reference Foxglove client (ctest: live_foxglove_peer, label live).
#   run_peer.sh SERVER_EXE STATIC_DIR WORK_DIR [MESSAGES_PER_CHANNEL [RATE_HZ [--lossy]]]
# Installs the pinned @foxglove/ws-protocol into WORK_DIR (install.sh), starts live_test_server on
# port 0, waits for its port file, runs client.mjs (checks in its header) and then checks that the
# server printed the message the client published. Waits on events (the port file, the client's
# exit, the server's lines), never on a fixed sleep.
# Exit 0: passed; 1: a check failed; 77: skipped (no node/npm, or the npm registry unreachable).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -ge 3 ] || { echo "usage: run_peer.sh SERVER_EXE STATIC_DIR WORK_DIR [MESSAGES [RATE [--lossy]]]" >&2; exit 2; }
server_exe=$1 static_dir=$2 work=$3 messages=${4:-200} rate=${5:-200} lossy=${6:-}
rc=0
"$here/install.sh" "$work" || rc=$?
[ "$rc" -eq 0 ] || exit "$rc"

port_file="$work/port" server_log="$work/server.log"
rm -f "$port_file" "$server_log"
"$server_exe" --port-file "$port_file" --static-dir "$static_dir" --messages "$messages" --rate "$rate" >"$server_log" 2>&1 &
server_pid=$!
cleanup() { kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; }
trap cleanup EXIT

# The port file appears (renamed into place whole) once the server listens.
for _ in $(seq 1 500); do
  [ -s "$port_file" ] && break
  kill -0 "$server_pid" 2>/dev/null || { echo "live_test_server exited early:" >&2; cat "$server_log" >&2; exit 1; }
  sleep 0.02
done
[ -s "$port_file" ] || { echo "no port file after 10 s" >&2; exit 1; }
port=$(cat "$port_file")

status=0
node "$here/client.mjs" "$work/node_modules" "$port" "$messages" $lossy || status=$?
kill -TERM "$server_pid"
wait "$server_pid" || { echo "live_test_server failed:" >&2; cat "$server_log" >&2; exit 1; }
trap - EXIT
cat "$server_log"
[ "$status" -eq 0 ] || { echo "the reference client failed (exit $status)" >&2; exit 1; }
grep -q '^client message /auv/command json {"cmd":"hold","token":"tok-' "$server_log" ||
  { echo "the server did not print the client's message" >&2; exit 1; }
grep -q 'protocol_errors=0 ' "$server_log" || { echo "the server counted protocol errors" >&2; exit 1; }
echo "live_foxglove_peer: passed"
