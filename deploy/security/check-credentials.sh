#!/usr/bin/env bash
# Checks a DDS Security credential set (make-credentials.sh) before any process uses it.
#
#   deploy/security/check-credentials.sh DIR [IDENTITY ...]     (default: every identity in DIR)
#
# For governance.p7s and each identity's permissions.p7s: the S/MIME signature verifies against
# DIR/ca/permissions_ca.pem (a file altered after signing does not) and the grant is still valid
# (<validity>). For each identity's identity.pem: it verifies against DIR/ca/identity_ca.pem and
# has not expired, and identity_key.pem is its key. Every file security.xml names must exist.
# The first problem ends the check: one line "FILE: reason" on stderr and exit 2. Exit 0: usable.
set -uo pipefail

usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; }
case "${1:-}" in
  -h|--help) usage; exit 0 ;;
  "") echo "check-credentials: error: give the credentials folder DIR (see --help)" >&2; exit 2 ;;
esac
dir=$1; shift
bad() {  # file reason
  printf 'check-credentials: %s: %s\n' "$1" "$2" >&2
  exit 2
}
[ -d "$dir" ] || bad "$dir" "no such credentials folder (make one with deploy/security/make-credentials.sh)"
dir=$(cd "$dir" && pwd)
identities=("$@")
if [ ${#identities[@]} -eq 0 ]; then
  for d in "$dir"/*/security.xml; do [ -e "$d" ] && identities+=("$(basename "$(dirname "$d")")"); done
  [ ${#identities[@]} -gt 0 ] || bad "$dir" "no identity folder with a security.xml"
fi
need() { [ -s "$1" ] || bad "$1" "missing or empty"; }
openssl_why() { sed -n 's/^[0-9A-F]*:error:[0-9A-F]*:[^:]*:[^:]*:\([^:]*\).*$/\1/p; s/^error [0-9]* at [0-9]* depth lookup: \(.*\)$/\1/p' | head -n 1; }
now=$(date -u +%s)

perm_ca="$dir/ca/permissions_ca.pem" id_ca="$dir/ca/identity_ca.pem"
need "$perm_ca"; need "$id_ca"
signed() {  # file.p7s: verifies it and checks the <validity> of the grants it holds
  local f=$1 content why t
  need "$f"
  if ! content=$(openssl smime -verify -in "$f" -CAfile "$perm_ca" 2> "$tmp"); then
    why=$(openssl_why < "$tmp")
    bad "$f" "signature does not verify against $perm_ca (altered after signing, or signed by another CA)${why:+: $why}"
  fi
  t=$(sed -n 's:.*<not_after>\([^<]*\)</not_after>.*:\1:p' <<< "$content" | head -n 1)
  if [ -n "$t" ] && [ "$(date -u -d "$t" +%s 2>/dev/null || echo 0)" -le "$now" ]; then
    bad "$f" "the grant expired at ${t}Z (validity/not_after): make new credentials"
  fi
  t=$(sed -n 's:.*<not_before>\([^<]*\)</not_before>.*:\1:p' <<< "$content" | head -n 1)
  if [ -n "$t" ] && [ "$(date -u -d "$t" +%s 2>/dev/null || echo 0)" -gt "$now" ]; then
    bad "$f" "the grant is not valid before ${t}Z (validity/not_before): is this computer's clock right?"
  fi
}
tmp=$(mktemp) || exit 1
trap 'rm -f "$tmp"' EXIT
signed "$dir/governance.p7s"
for id in "${identities[@]}"; do
  d="$dir/$id"
  need "$d/security.xml"
  # Every file the fragment names (file: URIs) must be there: Cyclone reports a missing one only as
  # a missing one only as a refused participant. A fragment naming files outside DIR (a folder
  # copied or moved after make-credentials.sh) would load credentials other than the ones checked.
  while read -r f; do
    case "$f" in "$dir"/*) ;; *) bad "$d/security.xml" "names $f, outside $dir (folder moved or copied? make the credentials again)" ;; esac
    need "$f"
  done < <(sed -n 's|.*>file:\([^<]*\)<.*|\1|p' "$d/security.xml")
  need "$d/identity.pem"; need "$d/identity_key.pem"
  if ! openssl verify -CAfile "$id_ca" "$d/identity.pem" > "$tmp" 2>&1; then
    why=$(openssl_why < "$tmp")
    bad "$d/identity.pem" "does not verify against $id_ca: ${why:-$(tail -n 1 "$tmp")}"
  fi
  [ "$(openssl x509 -in "$d/identity.pem" -noout -pubkey 2>/dev/null)" = \
    "$(openssl pkey -in "$d/identity_key.pem" -pubout 2>/dev/null)" ] ||
    bad "$d/identity_key.pem" "is not the key of $d/identity.pem"
  signed "$d/permissions.p7s"
done
echo "credentials in $dir verified: governance, ${identities[*]}"
