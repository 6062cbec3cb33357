#!/usr/bin/env bash
# The test command: install what is missing, build, and run every test (unit, scenario, DDS,
# multi-process stack, report). Extra arguments go to ctest (e.g. -L stack).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo/deploy/build.sh"
cd "$repo/build"
r=0
ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@" || r=$?
# The security and multihost tests measure what a reader of this log wants (round trips, recovery,
# the cost of security): print what they printed, passed or not (ctest keeps it in its log only).
python3 "$repo/tests/support/print_test_output.py" Testing/Temporary/LastTest.log '^(security|multihost)_|^live_secured$'
exit "$r"
