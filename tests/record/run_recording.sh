#!/usr/bin/env bash
# A run's recording (run.mcap) from auv-sim run, end to end (ctest record_offline_run, label recording):
# complete, its export gives back the run folder byte for byte, the independent @mcap reader reads it
# indexed and agrees field for field with the CSV export, and a cut or damaged copy is reported as
# such, with what was recovered, never accepted silently.
#   run_recording.sh BIN_DIR WORK_DIR
# Exit 0 passed, 1 failed (the peer part is skipped, saying so, only without node/npm).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 2 ] || { echo "usage: run_recording.sh BIN_DIR WORK_DIR" >&2; exit 2; }
bin=$1 work=$2
rm -rf "$work/run" "$work/norec" "$work/run_report" "$work/from" "$work/csv" "$work/cut" && mkdir -p "$work"
passed=0 failed=0
check() { local what=$1; shift; if "$@"; then echo "ok: $what"; passed=$((passed + 1)); else echo "FAIL: $what"; failed=$((failed + 1)); fi; }
exits() { local want=$1; shift; "$@"; [ $? -eq "$want" ]; }

check "auv-sim runs fault1 for 40 s" "$bin/auv-sim" run --scenario fault1 --duration 40 --out "$work/run" --quiet
check "it wrote run.mcap" test -s "$work/run/run.mcap"
"$bin/auv-tap" info "$work/run/run.mcap" > "$work/info.txt"; r=$?
cat "$work/info.txt"
check "auv-tap info: complete (exit $r)" test "$r" -eq 0
check "auv-tap info: 4001 states" grep -Eq "auv_VehicleState +4001 messages" "$work/info.txt"
check "export --run-folder" "$bin/auv-tap" export "$work/run/run.mcap" --run-folder "$work/from"
for f in timeseries.csv metrics.json config.yaml; do
  check "$f from run.mcap alone equals auv-sim's byte for byte" cmp "$work/run/$f" "$work/from/$f"
done
check "auv-report on the folder" "$bin/auv-report" --no-figures "$work/run"
check "auv-report on run.mcap alone" "$bin/auv-report" --no-figures "$work/run/run.mcap"
check "the report from run.mcap alone equals the folder's (but for its folder line)" \
  diff <(grep -v '^Run folder:' "$work/run/report.md") <(grep -v '^Run folder:' "$work/run/run_report/report.md")
check "export --csv" "$bin/auv-tap" export "$work/run/run.mcap" --csv "$work/csv"
check "the CSV export has a row per state" test "$(($(wc -l < "$work/csv/vehicle_state.csv") - 1))" -eq 4001

check "auv-sim run --no-recording writes the same run folder without run.mcap" \
  "$bin/auv-sim" run --scenario fault1 --duration 40 --out "$work/norec" --quiet --no-recording
check "--no-recording: no run.mcap" test ! -e "$work/norec/run.mcap"
check "--no-recording: the same timeseries.csv" cmp "$work/run/timeseries.csv" "$work/norec/timeseries.csv"

# The independent reader: indexed, CRCs checked, fields equal to the export's.
if command -v node > /dev/null && command -v npm > /dev/null; then
  if "$here/peer/install.sh" "$work/peer" > "$work/install.log" 2>&1; then
    MCAP_PEER_DIR="$work/peer" node --single-threaded "$here/peer/read_mcap.mjs" "$work/run/run.mcap" > "$work/peer.json"
    check "@mcap/core reads auv-sim's run.mcap indexed" test $? -eq 0
    check "@mcap/core: channels, schemas, counts, monotonic times, first and last fields equal the CSV export" \
      python3 "$here/check_run_peer.py" "$work/peer.json" "$work/csv" --published 4001
  else
    cat "$work/install.log"
    check "the pinned @mcap packages install" false
  fi
else
  echo "SKIP (peer part): node/npm not found"
fi

# Damage is reported, with what was recovered; nothing damaged passes for whole.
size=$(stat -c %s "$work/run/run.mcap")
mkdir -p "$work/cut"
head -c $((size * 6 / 10)) "$work/run/run.mcap" > "$work/cut/cut.mcap"
"$bin/auv-tap" info "$work/cut/cut.mcap" > "$work/cut/info.txt" 2> "$work/cut/info.err"; r=$?
cat "$work/cut/info.txt" "$work/cut/info.err"
check "a cut file: auv-tap info exits 4 (got $r)" test "$r" -eq 4
check "a cut file: it says DAMAGED" grep -q DAMAGED "$work/cut/info.txt"
check "a cut file: it says where and what was recovered" grep -Eq "recovered [0-9]+ messages .*bytes 0\.\.[0-9]+ of $((size * 6 / 10))" "$work/cut/info.err"
check "a cut file: truncated, at a byte offset" grep -Eq "byte [0-9]+: truncated" "$work/cut/info.err"
"$bin/auv-tap" export "$work/cut/cut.mcap" --run-folder "$work/cut/from" 2> "$work/cut/export.err"; r=$?
check "a cut file: export writes what it holds and exits 4 (got $r)" test "$r" -eq 4
n=$(($(wc -l < "$work/cut/from/timeseries.csv") - 1))
check "a cut file: its $n rows are the run's first $n" cmp "$work/cut/from/timeseries.csv" <(head -n $((n + 1)) "$work/run/timeseries.csv")
check "a cut file: fewer rows than the run" test "$n" -lt 4001
cp "$work/run/run.mcap" "$work/cut/flipped.mcap"
printf '\xff' | dd of="$work/cut/flipped.mcap" bs=1 seek=$((size / 3)) conv=notrunc status=none
"$bin/auv-tap" info "$work/cut/flipped.mcap" > /dev/null 2> "$work/cut/flipped.err"; r=$?
cat "$work/cut/flipped.err"
check "a flipped byte: auv-tap info exits 4 (got $r)" test "$r" -eq 4
check "a flipped byte: the bad chunk is named, the others recovered" grep -Eq "byte [0-9]+: .*(CRC|zstd|decompress)" "$work/cut/flipped.err"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
