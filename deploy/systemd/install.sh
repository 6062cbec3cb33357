#!/usr/bin/env bash
# Installs the stack's systemd units for a vehicle computer, with this build's paths substituted:
#   deploy/systemd/install.sh [--bin DIR] [--conf DIR] [--units DIR] [--scenario NAME|FILE]
#     --bin       the executables (default: this repository's build/bin)
#     --conf      configuration folder (default /etc/auv): stack.env, stack-config.yaml and
#                 cyclonedds.xml are written there unless they exist (an operator's edits are kept)
#     --units     where the units go (default /etc/systemd/system)
#     --scenario  the scenario resolved into stack-config.yaml (default healthy; validated here)
# Then: systemctl daemon-reload && systemctl start auv-stack.target (docs/deployment.md).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin="$repo/build/bin" conf=/etc/auv units=/etc/systemd/system scenario=healthy

usage() { echo "install.sh: $1 (usage: install.sh [--bin DIR] [--conf DIR] [--units DIR] [--scenario NAME|FILE])" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --bin|--conf|--units|--scenario)
      [ $# -ge 2 ] && [ -n "$2" ] || usage "$1 needs a value"
      declare "${1#--}=$2"; shift 2 ;;
    *) usage "unknown argument '$1'" ;;
  esac
done
for b in auv-plant auv-monitor auv-controller auv-faults auv-sim; do
  [ -x "$bin/$b" ] || { echo "install.sh: $bin/$b not found: build first (cmake --build build) or pass --bin DIR" >&2; exit 1; }
done
bin=$(cd "$bin" && pwd)
mkdir -p "$conf" "$units/auv-.service.d"
conf=$(cd "$conf" && pwd)

subst() { sed -e "s|@BIN@|$bin|g" -e "s|@CONF@|$conf|g" "$1" >"$2"; }
for u in "$here"/auv-*.service "$here"/auv-stack.target; do subst "$u" "$units/$(basename "$u")"; done
subst "$here/auv-.service.d/10-stack.conf" "$units/auv-.service.d/10-stack.conf"

[ -e "$conf/stack.env" ] || subst "$here/stack.env" "$conf/stack.env"
[ -e "$conf/cyclonedds.xml" ] || cp "$repo/deploy/cyclonedds-loopback.xml" "$conf/cyclonedds.xml"
if [ ! -e "$conf/stack-config.yaml" ]; then
  # Validated once, here: a configuration error stops the install (exit 2), not a running vehicle.
  "$bin/auv-sim" check --scenario "$scenario" --write "$conf/stack-config.yaml" >/dev/null
fi
echo "install.sh: units in $units (executables $bin), configuration in $conf"
echo "install.sh: next: systemctl daemon-reload && systemctl enable --now auv-stack.target"
