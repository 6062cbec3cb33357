#!/usr/bin/env bash
# Installs what is missing (Debian packages) and builds the project (Release, build/).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo/deploy/install-deps.sh"
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$repo" -B "$repo/build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$repo/build" -j"$jobs"
