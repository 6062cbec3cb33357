#!/usr/bin/env bash
# install.sh WORK_DIR: the pinned reference Foxglove client (@foxglove/ws-protocol 0.8.0 and ws
# 8.23.2, package-lock.json beside this file) into WORK_DIR/node_modules (tests/support/npm_ci.sh:
# exit 0 installed, 77 no node/npm, 1 npm failed).
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: install.sh WORK_DIR" >&2; exit 2; }
exec "$here/../../support/npm_ci.sh" "$here" "$1" "the Foxglove peer test"
