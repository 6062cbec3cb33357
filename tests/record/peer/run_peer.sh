#!/usr/bin/env bash
# Our MCAP files read by the @mcap packages' indexed reader (ctest: record_mcap_peer, label recording).
#   run_peer.sh WRITE_SAMPLE_EXE WORK_DIR
# write_sample_mcap writes a file and what it wrote (expected.json); read_mcap.mjs reads the file
# indexed (peer.json); check_peer.py compares the two.
# Exit 0: passed; 1: a check failed; 77: skipped (node or npm missing).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 2 ] || { echo "usage: run_peer.sh WRITE_SAMPLE_EXE WORK_DIR" >&2; exit 2; }
writer=$1 work=$2
"$here/install.sh" "$work"
status=$?
[ "$status" -eq 0 ] || exit "$status"
set -e
"$writer" "$work/sample.mcap" "$work/expected.json"
MCAP_PEER_DIR="$work" node "$here/read_mcap.mjs" "$work/sample.mcap" >"$work/peer.json"
python3 "$here/check_peer.py" "$work/expected.json" "$work/peer.json"
