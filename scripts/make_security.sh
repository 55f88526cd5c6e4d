#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Makes a test PKI for DDS Security (`--secure DIR`) with openssl: an identity CA, a permissions CA,
# one governance document (discovery, liveliness and every fapcast topic encrypted; only
# authenticated, permitted participants may join) and one directory per participant:
#   OUT_DIR/tracker   may publish the fapcast topics and read the face descriptions (a
#                     tracker_node --publish)
#   OUT_DIR/player    may subscribe to them (player_node --live); it may not publish
#   OUT_DIR/mallory   a genuine identity whose genuine permissions let it join the domain but
#                     deny every fapcast topic
#   OUT_DIR/forger    a genuine identity with permissions it signed itself (its own "permissions
#                     CA"), allowing everything: the others must reject it
# Each participant directory holds the six files --secure reads:
#   identity_ca.pem  identity.pem  identity_key.pem  permissions_ca.pem  governance.p7s  permissions.p7s
# OUT_DIR/ca/ keeps the CAs' keys and the unsigned XML. Test keys only: unencrypted, valid 30 days.
# Usage: scripts/make_security.sh OUT_DIR [--days N]      (needs openssl)
set -euo pipefail

usage() { echo "usage: make_security.sh OUT_DIR [--days N]" >&2; exit 2; }
[ $# -ge 1 ] || usage
out=$1
shift
days=30
while [ $# -gt 0 ]; do
  case "$1" in
    --days) [ $# -ge 2 ] || usage; days=$2; shift 2 ;;
    *) echo "make_security: error: unknown option '$1'" >&2; usage ;;
  esac
done
[[ "$days" =~ ^[1-9][0-9]*$ ]] || { echo "make_security: error: --days must be a positive integer, got '$days'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make_security: error: openssl not found (apt-get install openssl)" >&2; exit 1; }

mkdir -p "$out/ca"
out=$(cd "$out" && pwd)
ca=$out/ca
log=$ca/openssl.log
: >"$log"

ossl() { openssl "$@" >>"$log" 2>&1 || { echo "make_security: error: openssl $1 failed (see $log)" >&2; exit 1; }; }

# A CA: self-signed P-256 key and certificate.
make_ca() {  # name subject
  ossl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$ca/$1_key.pem" -out "$ca/$1.pem" -days "$days" -subj "$2"
}
# An identity: key + certificate signed by the identity CA.
make_identity() {  # who
  local dir=$out/$1
  mkdir -p "$dir"
  ossl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$dir/identity_key.pem" -out "$ca/$1.csr" -subj "/CN=$1/O=fapcast"
  ossl x509 -req -in "$ca/$1.csr" -CA "$ca/identity_ca.pem" -CAkey "$ca/identity_ca_key.pem" \
    -CAcreateserial -out "$dir/identity.pem" -days "$days"
  chmod 600 "$dir/identity_key.pem"
  cp "$ca/identity_ca.pem" "$dir/identity_ca.pem"
}
# S/MIME signature as the access-control plugin expects (text, detached multipart/signed).
sign() {  # in out ca_name
  ossl smime -sign -in "$1" -text -out "$2" -signer "$ca/$3.pem" -inkey "$ca/$3_key.pem"
}

make_ca identity_ca "/CN=fapcast test identity CA/O=fapcast"
make_ca permissions_ca "/CN=fapcast test permissions CA/O=fapcast"
make_ca forger_permissions_ca "/CN=forger's own permissions CA/O=fapcast"
for who in tracker player mallory forger; do
  make_identity "$who"
done

cat >"$ca/governance.xml" <<'G'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
 <domain_access_rules><domain_rule>
  <domains><id_range><min>0</min><max>230</max></id_range></domains>
  <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
  <enable_join_access_control>true</enable_join_access_control>
  <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
  <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
  <rtps_protection_kind>NONE</rtps_protection_kind>
  <topic_access_rules><topic_rule>
   <topic_expression>*</topic_expression>
   <enable_discovery_protection>true</enable_discovery_protection>
   <enable_liveliness_protection>true</enable_liveliness_protection>
   <enable_read_access_control>true</enable_read_access_control>
   <enable_write_access_control>true</enable_write_access_control>
   <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
   <data_protection_kind>ENCRYPT</data_protection_kind>
  </topic_rule></topic_access_rules>
 </domain_rule></domain_access_rules>
</dds>
G

# A rule on topics matching PATTERN of domains 0..230, for each verb (publish, subscribe).
# fapcast uses the default partition only, which a rule without <partitions> covers.
rule() {  # allow|deny pattern verbs...
  local kind=$1 pattern=$2
  shift 2
  echo "   <${kind}_rule><domains><id_range><min>0</min><max>230</max></id_range></domains>"
  for verb in "$@"; do
    echo "    <$verb><topics><topic>$pattern</topic></topics></$verb>"
  done
  echo "   </${kind}_rule>"
}
permissions() {  # who, then the grant's rules on stdin
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">'
  echo ' <permissions>'
  echo "  <grant name=\"${1}_grant\"><subject_name>CN=${1},O=fapcast</subject_name>"
  echo "   <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2036-01-01T00:00:00</not_after></validity>"
  cat
  echo "   <default>DENY</default></grant>"
  echo ' </permissions>'
  echo '</dds>'
}
# A tracker also reads the face descriptions: that is how it hears of another tracker publishing
# its face id.
{ rule allow 'fapcast_*' publish; rule allow 'fapcast_FaceDescription' subscribe; } |
  permissions tracker >"$ca/permissions_tracker.xml"
rule allow 'fapcast_*' subscribe | permissions player >"$ca/permissions_player.xml"
# mallory may join the domain (a topic of its own) but is denied every fapcast topic.
{ rule deny 'fapcast_*' publish subscribe; rule allow 'lobby_*' publish subscribe; } |
  permissions mallory >"$ca/permissions_mallory.xml"
rule allow '*' publish subscribe | permissions forger >"$ca/permissions_forger.xml"

sign "$ca/governance.xml" "$ca/governance.p7s" permissions_ca
sign "$ca/governance.xml" "$ca/governance_forger.p7s" forger_permissions_ca
for who in tracker player mallory forger; do
  dir=$out/$who
  if [ "$who" = forger ]; then
    sign "$ca/permissions_$who.xml" "$dir/permissions.p7s" forger_permissions_ca
    cp "$ca/governance_forger.p7s" "$dir/governance.p7s"
    cp "$ca/forger_permissions_ca.pem" "$dir/permissions_ca.pem"
  else
    sign "$ca/permissions_$who.xml" "$dir/permissions.p7s" permissions_ca
    cp "$ca/governance.p7s" "$dir/governance.p7s"
    cp "$ca/permissions_ca.pem" "$dir/permissions_ca.pem"
  fi
done
rm -f "$ca"/*.csr
echo "make_security: wrote $out/{tracker,player,mallory,forger} (--secure DIR), CAs in $out/ca, valid $days days"
