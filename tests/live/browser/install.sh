#!/usr/bin/env bash
# install.sh DIR: the dashboard browser test's pinned npm packages (package-lock.json beside this
# file: playwright-core 1.66.0, @foxglove/ws-protocol 0.8.0, ws 8.23.2) into DIR/node_modules
# (tests/support/npm_ci.sh: exit 0 installed, 77 no node/npm, 1 npm failed). Then:
# NODE_PATH=DIR/node_modules node dashboard_check.mjs … (or fake_server.mjs …).
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: install.sh DIR" >&2; exit 2; }
exec "$here/../../support/npm_ci.sh" "$here" "$1" "the dashboard's browser test"
