#!/usr/bin/env bash
# Our MCAP files read by the @mcap packages' indexed reader (ctest: record_mcap_peer, label recording).
#   run_peer.sh WRITE_SAMPLE_EXE WORK_DIR
# write_sample_mcap writes a file and what it wrote (expected.json); read_mcap.mjs reads the file
# indexed (peer.json); check_peer.py compares the two. Then the peer must refuse, loudly, the same file
# cut before its footer (what a killed writer leaves): it proves read_mcap.mjs reads through the index.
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
# Each read is bounded: a peer that hangs fails in a minute, named, instead of at the test's timeout.
# --single-threaded: node 20 can deadlock in process.exit while a background TurboFan job waits for a GC
# (gdb: the main thread in NodePlatform::Shutdown joining a worker in CollectionBarrier::AwaitCollectionBackground).
# Beside a loaded CI that hung 1 read in 6 to 20 after the whole answer was written; with the flag 0 in 60.
node=(node --single-threaded)
MCAP_PEER_DIR="$work" timeout 60 "${node[@]}" "$here/read_mcap.mjs" "$work/sample.mcap" >"$work/peer.json" ||
  { echo "FAIL: the peer did not read sample.mcap within 60 s (exit $?)" >&2; exit 1; }
python3 "$here/check_peer.py" "$work/expected.json" "$work/peer.json"
head -c "$(($(stat -c %s "$work/sample.mcap") - 200))" "$work/sample.mcap" >"$work/cut.mcap"
set +e
MCAP_PEER_DIR="$work" timeout 60 "${node[@]}" "$here/read_mcap.mjs" "$work/cut.mcap" >"$work/cut.json" 2>"$work/cut.err"
cut_status=$?
set -e
[ "$cut_status" -ne 124 ] || { echo "FAIL: the peer hung on the cut file (60 s)" >&2; exit 1; }
if [ "$cut_status" -eq 0 ]; then
  echo "FAIL: the peer read a file without footer or summary as if it were indexed" >&2
  exit 1
fi
echo "record_mcap_peer: a file cut before its footer is refused by the indexed reader: $(head -n 1 "$work/cut.err")"
