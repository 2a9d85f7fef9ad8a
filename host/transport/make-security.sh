#!/usr/bin/env bash
# Makes the DDS Security files of lieact (docs/transport.md "Security") with openssl:
# an identity CA and a permissions CA (EC P-256, self-signed), one certificate and key per
# identity signed by the identity CA, the governance document and one permissions document per
# identity, both S/MIME-signed by the permissions CA. Identities and what they may do:
#   association  publishes rt/lieact/activation and rt/lieact/command, reads the status topics
#   bridge       (the controller side) reads activation and command, publishes the status topics
#   monitor      reads the status topics only
#   intruder     a valid identity whose permissions allow nothing but reading the status
#   stranger     an identity signed by a CA the domain does not trust (created in <dir>/foreign)
#   perf         ddsperf's topics (DDSPerf*) only: the benchmark's secured reference
# Governance: no unauthenticated participants, join access control, read and write access
# control on every lieact topic except reading the status topics (any authenticated
# participant may monitor), payloads encrypted.
# usage: make-security.sh <dir> [domain_min domain_max]     (files are rewritten every time)
set -euo pipefail
set -f  # topic expressions (DDSPerf*) are words, never file globs
dir=$1
dmin=${2:-0}
dmax=${3:-230}
mkdir -p "$dir" "$dir/foreign"
cd "$dir"
days=3650
ca() {  # ca <name> <common name>
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$1_key.pem" -out "$1.pem" \
    -days $days -subj "/C=DE/O=lieact/CN=$2" 2>/dev/null
}
identity() {  # identity <name> <ca prefix> <out prefix>
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$3_key.pem" -out "$3.csr" \
    -subj "/C=DE/O=lieact/CN=$1" 2>/dev/null
  openssl x509 -req -in "$3.csr" -CA "$2.pem" -CAkey "$2_key.pem" -CAcreateserial -out "$3_cert.pem" -days $days \
    2>/dev/null
  rm -f "$3.csr"
}
sign() {  # sign <xml> <p7s>
  openssl smime -sign -in "$1" -text -out "$2" -signer permissions_ca.pem -inkey permissions_ca_key.pem
}
ca identity_ca "lieact identity CA"
ca permissions_ca "lieact permissions CA"
for who in association bridge monitor intruder perf; do identity "$who" identity_ca "$who"; done
# A stranger: its own CA, which the domain does not trust.
(cd foreign && ca identity_ca "some other CA" && identity stranger identity_ca stranger)
cp foreign/stranger_cert.pem foreign/stranger_key.pem .

status_topics="rt/lieact/status rt/lieact/joint_states rt/lieact/tool_pose rt/lieact/tool_twist"
control_topics="rt/lieact/activation rt/lieact/activation_be rt/lieact/command"
domains="<domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"
rule() {  # rule <expression> <read control> <write control>
  cat <<R
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>false</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>$2</enable_read_access_control>
          <enable_write_access_control>$3</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
R
}
{
  cat <<G
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>NONE</discovery_protection_kind>
      <liveliness_protection_kind>NONE</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
G
  for t in $status_topics; do rule "$t" false true; done
  rule "*" true true
  cat <<G
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
G
} > governance.xml
sign governance.xml governance.p7s

topics() { for t in "$@"; do printf '<topic>%s</topic>' "$t"; done; }
grant() {  # grant <who> <publish topics> <subscribe topics> [partition expression]
  local pub="" sub="" part=""
  [ -n "${4:-}" ] && part="<partitions><partition>$4</partition></partitions>"
  [ -n "$2" ] && pub="<publish><topics>$(topics $2)</topics>$part</publish>"
  [ -n "$3" ] && sub="<subscribe><topics>$(topics $3)</topics>$part</subscribe>"
  cat > "$1_permissions.xml" <<P
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>CN=$1,O=lieact,C=DE</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>
      <allow_rule>
        $domains
        $pub
        $sub
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
P
  sign "$1_permissions.xml" "$1_permissions.p7s"
}
grant association "$control_topics" "$status_topics"
grant bridge "$status_topics" "$control_topics"
grant monitor "" "$status_topics"
grant intruder "" "$status_topics"
grant stranger "$control_topics" "$status_topics"
grant perf "DDSPerf*" "DDSPerf*" "*"  # ddsperf uses its own partition
echo "make-security: identities association bridge monitor intruder perf stranger in $dir (domains $dmin..$dmax)"
