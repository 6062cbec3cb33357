#!/usr/bin/env bash
# Makes a DDS Security credential set (Cyclone DDS 0.10.2 plugins) for one vehicle, with openssl.
#
#   deploy/security/make-credentials.sh --vehicle-id N --out DIR [--days D] [--force]
#
# DIR/ca/identity_ca.pem, identity_ca_key.pem        the identity CA (signs one certificate per process)
# DIR/ca/permissions_ca.pem, permissions_ca_key.pem  the permissions CA (signs governance and permissions)
# DIR/governance.xml, governance.p7s                 the domain rules, signed
# DIR/I/identity.pem, identity_key.pem               for each identity I (controller plant bridge nav
# DIR/I/permissions.xml, permissions.p7s               faults monitor tap live): its certificate, key
# DIR/I/security.xml                                   and least-privilege grant, and the Cyclone
#                                                      <Security> fragment that `--secure DIR` loads
#
# Every certificate and grant is valid from now for --days D (default 365). An existing non-empty
# DIR is refused (exit 2) unless --force, which replaces the files this script writes and nothing
# else. Keys are written mode 0600 and never leave DIR: keep DIR out of git. Exit status: 0 made,
# 1 openssl failed, 2 usage error. What each identity may do: docs/security.md.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)  # physical: a symlinked deploy/ still finds the tree
repo=$(cd "$here/../.." && pwd)
usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
usage_error() {
  printf 'make-credentials: error: %s (see --help)\n' "$1" >&2
  exit 2
}

vehicle="" out="" days=365 force=0
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --force) force=1; shift; continue ;;
    --vehicle-id|--out|--days) [ $# -ge 2 ] && [ -n "$2" ] || usage_error "$1 needs a value" ;;
    *) usage_error "unknown argument '$1'" ;;
  esac
  case "$1" in
    --vehicle-id) vehicle=$2 ;;
    --out) out=$2 ;;
    --days) days=$2 ;;
  esac
  shift 2
done
[ -n "$vehicle" ] || usage_error "--vehicle-id N is required"
[ -n "$out" ] || usage_error "--out DIR is required"
[[ "$vehicle" =~ ^[0-9]+$ ]] || usage_error "--vehicle-id must be a whole number, not '$vehicle'"
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || usage_error "--days must be a whole number >= 1, not '$days'"
command -v openssl > /dev/null || { echo "make-credentials: error: openssl not found" >&2; exit 1; }

# The identities: one per process name passed to setup_process (the --secure fragment it loads).
identities=(controller plant bridge nav faults monitor tap live)
if [ -d "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
  [ "$force" -eq 1 ] || usage_error "$out is not empty: give another --out, or --force to replace its credentials"
  rm -rf "${out:?}/ca" "$out/governance.xml" "$out/governance.p7s"
  for i in "${identities[@]}"; do rm -rf "${out:?}/$i"; done
fi
mkdir -p "$out/ca"
out=$(cd "$out" && pwd)
umask 077

# Topic names, from the one place they are defined (AUV_DESCRIBE(T, ...) is DDS topic auv_T).
fields="$repo/idl/include/auv/dds/msg_fields.hpp"
mapfile -t all_topics < <(sed -n 's/^AUV_DESCRIBE(\([A-Za-z]*\),.*/auv_\1/p' "$fields")
[ "${#all_topics[@]}" -gt 0 ] || { echo "make-credentials: error: $fields: no AUV_DESCRIBE topics found" >&2; exit 1; }

# Least privilege: what each process writes and reads (the nodes' DataWriters and DataReaders).
# Monitor, tap and live observe everything.
declare -A pub sub
pub[controller]="ThrusterCommand ControllerStatus"; sub[controller]="VehicleState ThrusterStatus"
pub[plant]="VehicleState ThrusterStatus";          sub[plant]="ThrusterCommand FaultCommand"
pub[bridge]="VehicleState ThrusterStatus BridgeRequest"
sub[bridge]="ThrusterCommand VehicleState BridgeRequest ThrusterStatus"   # `auv-bridge arm` reads the status
pub[nav]="VehicleState";                           sub[nav]=""
pub[faults]="FaultCommand";                        sub[faults]="FaultCommand"  # numbers its events above the topic's
pub[monitor]="HealthStatus";                       sub[monitor]="*"
pub[tap]="";                                       sub[tap]="*"
pub[live]="FaultCommand";                          sub[live]="*"

topic_xml() {  # "T1 T2" or "*" (every topic): <topic> lines
  local t names=()
  if [ "$1" = "*" ]; then names=("${all_topics[@]}"); else for t in $1; do names+=("auv_$t"); done; fi
  for t in "${names[@]}"; do
    case " ${all_topics[*]} " in *" $t "*) ;; *) echo "make-credentials: error: unknown topic $t" >&2; exit 1 ;; esac
    printf '            <topic>%s</topic>\n' "$t"
  done
}

grant_xml() {  # publish|subscribe "T1 T2"|"*": the rule's element
  printf '<%s>\n          <topics>\n' "$1"
  topic_xml "$2"
  printf '          </topics>\n        </%s>\n' "$1"
}

# Cyclone 0.10.2's access control parser refuses a domain id above 230 in these files (0..232 elsewhere).
kMaxSecureDomain=230
org="AUV vehicle $vehicle"
subject_dn() { printf 'CN=%s,O=%s' "$1" "$org"; }   # as the permissions name it (RFC 4514 order)
not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)   # a peer whose clock is a little behind still accepts it
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
quiet() { "$@" > /dev/null 2>&1 || { echo "make-credentials: error: failed: $*" >&2; exit 1; }; }
sign() {  # xml p7s: S/MIME signed by the permissions CA, as Cyclone's access control plugin reads it
  quiet openssl smime -sign -text -in "$1" -out "$2" -signer "$out/ca/permissions_ca.pem" \
    -inkey "$out/ca/permissions_ca_key.pem"
}

# The two CAs (self-signed, prime256v1 ECDSA: Cyclone's auth plugin takes EC and RSA).
for ca in identity permissions; do
  quiet openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca/${ca}_ca_key.pem"
  quiet openssl req -x509 -new -sha256 -key "$out/ca/${ca}_ca_key.pem" -days "$days" \
    -subj "/O=$org/CN=$ca CA" -addext "basicConstraints=critical,CA:TRUE" -out "$out/ca/${ca}_ca.pem"
done

# Governance: nobody joins unauthenticated, every participant's permissions are checked (join,
# read and write access control on every topic), and everything is encrypted: commands and state,
# but also faults (a forged FaultCommand disables a thruster), health and bridge requests (arming);
# discovery and liveliness too, and every RTPS message is signed (heartbeats and acknowledgements
# included, which data protection alone leaves open to a forger on the link).
cat > "$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>${kMaxSecureDomain}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$out/governance.xml" "$out/governance.p7s"

for id in "${identities[@]}"; do
  d="$out/$id"
  mkdir -p "$d"
  quiet openssl ecparam -name prime256v1 -genkey -noout -out "$d/identity_key.pem"
  quiet openssl req -new -sha256 -key "$d/identity_key.pem" -subj "/O=$org/CN=$id" -out "$d/identity.csr"
  quiet openssl x509 -req -sha256 -days "$days" -in "$d/identity.csr" -CA "$out/ca/identity_ca.pem" \
    -CAkey "$out/ca/identity_ca_key.pem" -CAcreateserial -CAserial "$out/ca/identity_ca.srl" -out "$d/identity.pem"
  rm -f "$d/identity.csr"
  pub_xml="" sub_xml=""
  [ -z "${pub[$id]}" ] || pub_xml=$(grant_xml publish "${pub[$id]}")
  [ -z "${sub[$id]}" ] || sub_xml=$(grant_xml subscribe "${sub[$id]}")
  # No <partitions>: a grant then covers the default partition only, the one the stack uses.
  cat > "$d/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$id">
      <subject_name>$(subject_dn "$id")</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>${kMaxSecureDomain}</max></id_range></domains>
        ${pub_xml}
        ${sub_xml}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$d/permissions.xml" "$d/permissions.p7s"
  cat > "$d/security.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security for identity '$id' of vehicle $vehicle: appended to CYCLONEDDS_URI by --secure $out. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$out/ca/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:$d/identity.pem</IdentityCertificate>
        <PrivateKey>file:$d/identity_key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$out/ca/permissions_ca.pem</PermissionsCA>
        <Governance>file:$out/governance.p7s</Governance>
        <Permissions>file:$d/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
EOF
done
chmod 0644 "$out"/ca/*_ca.pem "$out"/governance.* "$out"/*/identity.pem "$out"/*/permissions.* "$out"/*/security.xml
echo "credentials for vehicle $vehicle (${identities[*]}) valid until ${not_after}Z in $out"
