#!/usr/bin/env bash
# MAVLink against an independent implementation (ctest: bridge_mavlink_peer, label bridge).
#   run_peer.sh VECTORS_EXE CALIBRATION.yaml WORK_DIR
# Installs the pinned node-mavlink into WORK_DIR (install.sh); our encoder writes frames, the peer
# decodes and checks them and encodes frames, our decoder checks those.
# Exit 0: passed; 1: a check failed; 77: skipped (no node/npm, or the npm registry unreachable).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 3 ] || { echo "usage: run_peer.sh VECTORS_EXE CALIBRATION.yaml WORK_DIR" >&2; exit 2; }
vectors=$1 calibration=$2 work=$3
. "$here/install.sh"
install_peer "$work"
"$vectors" write "$work/ours.bin" "$work/vectors.json" "$calibration"
NODE_PATH="$work/node_modules" node "$here/peer.js" "$work/ours.bin" "$work/vectors.json" "$work/theirs.bin"
"$vectors" check "$work/theirs.bin"
