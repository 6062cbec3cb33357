#!/usr/bin/env bash
# install.sh DIR: the pinned @mcap packages (package-lock.json beside this file) into
# DIR/node_modules (tests/support/npm_ci.sh: exit 0 installed, 77 no node/npm, 1 npm failed).
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: install.sh DIR" >&2; exit 2; }
exec "$here/../../support/npm_ci.sh" "$here" "$1" "the MCAP peer"
