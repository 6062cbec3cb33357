#!/usr/bin/env bash
# deploy/make-dds-config.sh as an operator meets it (label `multihost`, no DDS): the XML it writes
# holds this host's interface, multicast off, this host and every peer, the loopback file's index
# range, lease and tracing; every usage error is one line on stderr and exit 2, and a file it cannot
# write is exit 1 with nothing left behind. And a machine that refuses network namespaces: a
# multihost case says SKIPPED and exits 77, a skip for ctest, never a pass.
#   dds_config_test.sh REPO WORK_DIR
set -uo pipefail
repo=$1 work=$2
make="$repo/deploy/make-dds-config.sh"
rm -rf "$work"; mkdir -p "$work"
# shellcheck source=../support/checks.sh
. "$(dirname "${BASH_SOURCE[0]}")/../support/checks.sh"

check "--help prints the usage, exit 0" bash -c "'$make' --help | grep -q -- '--address A --peer B'"
check "a configuration for a host with two peers is written" \
  "$make" --address 192.168.10.1 --peer 192.168.10.2 --peer 192.168.10.3 --out "$work/a.xml"
# The file's facts, read back with an XML parser (a typo in the template would not parse).
check "it holds the interface, no multicast, itself and both peers, and the loopback file's values" python3 - "$work/a.xml" "$repo/deploy/cyclonedds-loopback.xml" <<'PY'
import sys
import xml.etree.ElementTree as ET
ns = {"c": "https://cdds.io/config"}
a, lo = (ET.parse(p).getroot().find("c:Domain", ns) for p in sys.argv[1:3])
def text(d, path):
    return d.find(path, ns).text
want = {
    "Domain Id": (a.get("Id"), "any"),
    "interface": (a.find("c:General/c:Interfaces/c:NetworkInterface", ns).get("address"), "192.168.10.1"),
    "AllowMulticast": (text(a, "c:General/c:AllowMulticast"), "false"),
    "ParticipantIndex": (text(a, "c:Discovery/c:ParticipantIndex"), "auto"),
    "peers": ([p.get("address") for p in a.findall("c:Discovery/c:Peers/c:Peer", ns)],
              ["192.168.10.1", "192.168.10.2", "192.168.10.3"]),
}
for path in ["c:Discovery/c:MaxAutoParticipantIndex", "c:Discovery/c:LeaseDuration", "c:Tracing/c:Verbosity",
             "c:Tracing/c:OutputFile"]:
    want[path] = (text(a, path), text(lo, path))
bad = ["%s: %r, want %r" % (k, got, exp) for k, (got, exp) in want.items() if got != exp]
print("\n".join("  " + b for b in bad) or "  " + ", ".join("%s=%s" % (k, v[0]) for k, v in want.items()))
sys.exit(1 if bad else 0)
PY
check "without --out the same XML goes to standard output" \
  bash -c "'$make' --address 192.168.10.1 --peer 192.168.10.2 --peer 192.168.10.3 | cmp -s - '$work/a.xml'"

usage_case() {  # expected-text args...: exit 2, one line on stderr containing the text, nothing on stdout
  local want=$1; shift
  local out err r
  out=$("$make" "$@" 2> "$work/err"); r=$?
  err=$(cat "$work/err")
  [ "$r" -eq 2 ] && [ -z "$out" ] && [ "$(wc -l < "$work/err")" -eq 1 ] && grep -qF -- "$want" <<< "$err" ||
    { echo "  '$*': status $r, stderr: $err"; return 1; }
}
check "no --address" usage_case "--address A is required" --peer 10.0.0.2
check "no --peer" usage_case "at least one --peer" --address 10.0.0.1
check "not a dotted quad" usage_case "not '10.0.1'" --address 10.0.1 --peer 10.0.0.2
check "an octet above 255" usage_case "not '10.0.0.256'" --address 10.0.0.1 --peer 10.0.0.256
check "a leading zero (read as octal by some tools)" usage_case "not '10.0.0.01'" --address 10.0.0.01 --peer 10.0.0.2
check "a multicast address" usage_case "not '239.255.0.1'" --address 239.255.0.1 --peer 10.0.0.2
check "0.0.0.0" usage_case "not '0.0.0.0'" --address 10.0.0.1 --peer 0.0.0.0
check "a host name" usage_case "not 'vehicle'" --address 10.0.0.1 --peer vehicle
check "the host itself as a peer" usage_case "this host's own --address" --address 10.0.0.1 --peer 10.0.0.1
check "a peer twice" usage_case "--peer 10.0.0.2 given twice" --address 10.0.0.1 --peer 10.0.0.2 --peer 10.0.0.2
check "--address twice" usage_case "--address given twice" --address 10.0.0.1 --address 10.0.0.3 --peer 10.0.0.2
check "an option without its value" usage_case "--peer needs a value" --address 10.0.0.1 --peer
check "an unknown option" usage_case "unknown argument '--multicast'" --address 10.0.0.1 --peer 10.0.0.2 --multicast
unwritable() {
  "$make" --address 10.0.0.1 --peer 10.0.0.2 --out "$work/no/such/x.xml" 2> "$work/err"
  local r=$?
  [ "$r" -eq 1 ] && [ ! -e "$work/no" ] && grep -q "cannot write $work/no/such/x.xml" "$work/err" || { echo "  status $r: $(cat "$work/err")"; return 1; }
}
check "an unwritable --out: exit 1, said, nothing left behind" unwritable

# `ip` as a container without CAP_SYS_ADMIN answers it (earlier on PATH than the real one).
real_ip=$(command -v ip)
mkdir -p "$work/refusing"
cat > "$work/refusing/ip" <<EOF
#!/usr/bin/env bash
if [ "\${1:-}" = netns ] && [ "\${2:-}" = add ]; then
  echo "mount --make-shared /run/netns failed: Operation not permitted" >&2
  exit 1
fi
exec "$real_ip" "\$@"
EOF
chmod +x "$work/refusing/ip"
refused() {
  PATH="$work/refusing:$PATH" bash "$(dirname "${BASH_SOURCE[0]}")/multihost_test.sh" fault1 /nonexistent "$repo" 198 \
    "$work/refused" > "$work/refused.log" 2>&1
  local r=$?
  sed 's/^/  /' "$work/refused.log"
  [ "$r" -eq 77 ] && grep -q "^SKIPPED: this machine refuses network namespaces" "$work/refused.log" &&
    ! grep -q "^PASS" "$work/refused.log"
}
check "namespaces refused: the multihost case says SKIPPED and exits 77 (skipped, not passed)" refused
checks_summary
