#!/usr/bin/env bash
# The test command: install what is missing, build, and run every test (unit, scenario, DDS,
# multi-process stack, report). Extra arguments go to ctest (e.g. -L stack).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo/deploy/build.sh"
cd "$repo/build"
ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
