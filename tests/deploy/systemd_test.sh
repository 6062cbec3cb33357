#!/usr/bin/env bash
# deploy/systemd/ checked as systemd would load it (label deploy):
#   systemd_test.sh BIN_DIR SOURCE_DIR WORK_DIR
# Installs the units with deploy/systemd/install.sh (this build's executables, a scratch configuration
# folder), runs `systemd-analyze verify` on them (drop-in included), checks the ordering and restart
# policy the units promise, and checks that verify refuses deliberately broken copies, so a unit that
# systemd would ignore or half-load cannot pass. Exit 77 (SKIP) without systemd-analyze.
set -euo pipefail
bin=$1 src=$2 work=$3
command -v systemd-analyze >/dev/null || { echo "SKIP: systemd-analyze not found (Debian: systemd)"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# verify DIR: 0 when systemd-analyze accepts every unit of DIR without a word (a bad value is only a
# warning to it, exit 0: here any message is a refusal). Prints what it said.
verify() {
  local dir=$1 r=0
  (cd "$dir" && SYSTEMD_UNIT_PATH="$dir:" systemd-analyze verify --man=no ./auv-*.service ./auv-stack.target) \
    >"$dir.out" 2>&1 || r=$?
  sed "s|^|  [$(basename "$dir")] |" "$dir.out"
  [ "$r" -eq 0 ] && [ ! -s "$dir.out" ]
}

units="$work/units"
bash "$src/deploy/systemd/install.sh" --bin "$bin" --conf "$work/etc" --units "$units" --scenario healthy
verify "$units" || fail "systemd-analyze verify refused the installed units"
echo "verify: $(ls "$units" | grep -c '^auv-.*\.\(service\|target\)$') units and the auv-.service.d drop-in accepted"

# What the units promise (docs/deployment.md): read from the installed copies.
has() { grep -qE "^$2" "$units/$1" || fail "$1 has no line '$2'"; }
for s in plant monitor controller faults; do
  has auv-stack.target "Wants=.*auv-$s\.service"
  has "auv-$s.service" "ExecStart=$bin/auv-$s "
done
has auv-monitor.service 'After=.*auv-plant\.service'
has auv-controller.service 'After=.*auv-plant\.service'
has auv-controller.service 'After=.*auv-monitor\.service'
has auv-faults.service 'After=.*auv-plant\.service'
if grep -q '^After=.*auv-' "$units/auv-plant.service"; then
  fail "auv-plant.service is ordered after another unit of the stack: it must start first"
fi
for key in 'Restart=on-failure' 'RestartSec=' 'StartLimitIntervalSec=' 'StartLimitBurst=' "EnvironmentFile=$work/etc/stack.env"; do
  has auv-.service.d/10-stack.conf "$key"
done
if grep -rq '^WatchdogSec=' "$units"; then fail "WatchdogSec= set, but no process calls sd_notify"; fi
[ -s "$work/etc/stack-config.yaml" ] || fail "install.sh wrote no stack-config.yaml"

# Broken copies must be refused: each one differs from the good set by one edit.
broken() {  # name, file, sed expression
  local dir="$work/broken_$1"
  cp -r "$units" "$dir"
  sed -i "$3" "$dir/$2"
  ! cmp -s "$units/$2" "$dir/$2" || fail "the edit '$3' of $2 changed nothing: the case tests nothing"
  if verify "$dir"; then fail "a broken copy ($1: $2) was accepted"; fi
  echo "refused as it must: $1"
}
broken restart_value auv-.service.d/10-stack.conf 's/^Restart=on-failure/Restart=on-failur/'
broken missing_binary auv-controller.service 's|auv-controller --|auv-controllr --|'
broken misspelt_key auv-monitor.service 's/^Wants=/Wnats=/'
broken no_execstart auv-faults.service '/^ExecStart=/d'
echo "systemd units: ok"
