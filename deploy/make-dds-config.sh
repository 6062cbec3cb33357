#!/usr/bin/env bash
# Writes the Cyclone DDS 0.10.2 configuration for one computer of a stack that spans several hosts
# joined by unicast only (no multicast: real vehicle links often lack it). Run it on each host
# with that host's address and the others' (docs/deployment.md):
#
#   deploy/make-dds-config.sh --address A --peer B [--peer C ...] [--out FILE]
#
#   --address A  this host's IPv4 address: the interface Cyclone uses is the one holding it
#   --peer B     another host of the stack (IPv4), repeated for each; A itself is added as a peer so
#                that the processes on this host also find each other
#   --out FILE   where to write the XML (default: standard output)
#
# Then: export CYCLONEDDS_URI=file://FILE (every process and tool of the project reads it). The
# domain stays the one each process is given (Domain Id="any"); the participant index range, the
# lease and the tracing are those of deploy/cyclonedds-loopback.xml, read from it. Exit 2 on a usage
# error (one line on stderr), 1 when FILE cannot be written.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
loopback="$here/cyclonedds-loopback.xml"

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
usage_error() {
  printf 'make-dds-config.sh: %s (see deploy/make-dds-config.sh --help)\n' "$1" >&2
  exit 2
}

# ipv4 TEXT: true for a dotted quad of a unicast host (four decimal octets 0..255 without leading
# zeros, which some tools read as octal); not 0.0.0.0, multicast (224-239), 240-255 or broadcast.
ipv4() {
  local IFS=. o octets
  [[ "$1" =~ ^[0-9]{1,3}(\.[0-9]{1,3}){3}$ ]] || return 1
  read -ra octets <<< "$1"
  for o in "${octets[@]}"; do
    [[ "$o" =~ ^(0|[1-9][0-9]*)$ ]] && [ "$o" -le 255 ] || return 1
  done
  [ "$1" != 0.0.0.0 ] && [ "${octets[0]}" -lt 224 ]
}

address="" out="" peers=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --address|--peer|--out)
      [ $# -ge 2 ] && [ -n "$2" ] || usage_error "$1 needs a value" ;;
    *) usage_error "unknown argument '$1'" ;;
  esac
  case "$1" in
    --address)
      [ -z "$address" ] || usage_error "--address given twice ('$address', '$2')"
      ipv4 "$2" || usage_error "--address must be this host's IPv4 unicast address (a.b.c.d), not '$2'"
      address=$2 ;;
    --peer)
      ipv4 "$2" || usage_error "--peer must be another host's IPv4 unicast address (a.b.c.d), not '$2'"
      for p in "${peers[@]}"; do [ "$p" != "$2" ] || usage_error "--peer $2 given twice"; done
      peers+=("$2") ;;
    --out) out=$2 ;;
  esac
  shift 2
done
[ -n "$address" ] || usage_error "--address A is required"
[ "${#peers[@]}" -gt 0 ] || usage_error "at least one --peer B is required (without peers and multicast nothing is discovered)"
for p in "${peers[@]}"; do
  [ "$p" != "$address" ] || usage_error "--peer $p is this host's own --address (it is added by itself)"
done

# The values shared with the single-host configuration: one place for each (the loopback file).
loopback_value() {  # element: its text in deploy/cyclonedds-loopback.xml
  local v
  v=$(sed -n "s:.*<$1>\([^<]*\)</$1>.*:\1:p" "$loopback" | head -n 1)
  [ -n "$v" ] || { echo "make-dds-config.sh: $loopback has no <$1>" >&2; exit 1; }
  echo "$v"
}
max_index=$(loopback_value MaxAutoParticipantIndex)
lease=$(loopback_value LeaseDuration)
verbosity=$(loopback_value Verbosity)
trace_out=$(loopback_value OutputFile)

xml() {  # (its comment holds no double hyphen: XML forbids one inside a comment)
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10.2 configuration for the host at $address of a stack on several hosts, unicast only.
  Made by deploy/make-dds-config.sh for this address and the peers $(IFS=' '; echo "${peers[*]}").
  Use:  export CYCLONEDDS_URI=file://<this file>
  Domain Id="any": the domain id each process is given (its domain option, \$AUV_DOMAIN) selects the domain.
  UDP ports (docs/deployment.md): 7400 + 250*domain + 10 + 2*index (discovery) and + 11 + 2*index
  (data), index 0..$max_index: one index per process of the domain on this host.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The interface that holds this host's address. -->
        <NetworkInterface address="$address"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery probes each peer at the fixed ports of every index up to the maximum. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>$max_index</MaxAutoParticipantIndex>
      <Peers>
        <!-- This host itself: its own processes find each other through it. -->
        <Peer address="$address"/>
EOF
  for p in "${peers[@]}"; do printf '        <Peer address="%s"/>\n' "$p"; done
  cat <<EOF
      </Peers>
      <!-- A participant not heard from for this long (a dead process, a pulled link) is dropped. -->
      <LeaseDuration>$lease</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>$verbosity</Verbosity>
      <OutputFile>$trace_out</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
EOF
}

if [ -z "$out" ]; then
  xml
  exit 0
fi
# Written whole or not at all: a process started meanwhile never reads half a file.
tmp="$out.tmp.$$"
if ! { xml > "$tmp"; } 2>/dev/null || ! mv -f "$tmp" "$out" 2>/dev/null; then
  rm -f "$tmp"
  echo "make-dds-config.sh: cannot write $out" >&2
  exit 1
fi
