#!/usr/bin/env bash
# Creates a DDS Security deployment for Apiary with openssl (docs/security.md):
# an identity CA, a permissions CA, the signed governance, and one identity per process
# (certificate, private key, signed permissions for that role's topics).
#
#   apiary-security.sh create DIR --uavs 1,2,3 [--workers worker1,worker2] [--days 365]
#                                 [--metadata-protection NONE|SIGN|ENCRYPT]
#       A new deployment in DIR (which must not exist): CAs, governance, and identities
#       planner, station, agent<ID> for each UAV, worker-<NAME> for each worker.
#       --metadata-protection (default NONE) protects every submessage too; a deployment that
#       a Cyclone DDS ground station joins needs SIGN (docs/ground-station.md).
#   apiary-security.sh issue DIR ROLE NAME [--days 365]
#       One more identity (or a rotated one: the old one is replaced) signed by DIR's CAs.
#       ROLE is planner, station, agent (NAME = the UAV id) or worker (NAME = worker name).
#
# Every identity directory DIR/<identity>/ holds what one process needs, and nothing
# secret of any other process: identity_ca.pem, permissions_ca.pem, governance.p7s,
# cert.pem, key.pem (mode 600), permissions.p7s. Point the process at it with
# --security DIR/<identity> (or APIARY_SECURITY_DIR). The CA keys stay in DIR/ca/.
set -euo pipefail

die() { echo "apiary-security: error: $*" >&2; exit 2; }
command -v openssl > /dev/null || die "openssl is not installed (scripts/setup.sh installs it)"

days=365
metadata=NONE
# Domains 0-230: Cyclone DDS 0.10's access control refuses a governance or permissions document
# naming a domain id above 230 ("Can not parse governance file"), so a wider range would lock
# a Cyclone ground station out of the deployment (docs/ground-station.md).
domain_max=230

subject_of() { openssl x509 -noout -subject -nameopt RFC2253 -in "$1" | sed 's/^subject=//'; }

make_ca() {  # make_ca DIR NAME
  # No keyUsage extension: a CA with a restricted keyUsage fails the S/MIME verification
  # of the governance and permissions documents.
  openssl ecparam -name prime256v1 -genkey -noout -out "$1/$2_key.pem" 2> /dev/null
  openssl req -new -x509 -sha256 -days "$days" -key "$1/$2_key.pem" -out "$1/$2_cert.pem" \
    -subj "/O=Apiary/CN=Apiary $2" -addext "basicConstraints=critical,CA:TRUE" 2> /dev/null
  chmod 600 "$1/$2_key.pem"
}

sign_doc() {  # sign_doc CA_DIR IN.xml OUT.p7s
  openssl smime -sign -text -in "$2" -out "$3" -signer "$1/permissions_ca_cert.pem" \
    -inkey "$1/permissions_ca_key.pem" 2> /dev/null
}

topics_xml() {  # topics_xml TOPIC... -> <topics> block
  printf '          <topics>\n'
  for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done
  printf '          </topics>\n'
}

# What each role may publish and subscribe (docs/security.md has the table).
role_rules() {  # role_rules ROLE NAME -> sets PUB and SUB arrays
  case "$1" in
    planner)
      PUB=("rt/apiary/uav*/plan" "rt/apiary/planner/status" "rt/apiary/eval/problem"
           "rt/apiary/workers/*/batch")
      SUB=("rt/apiary/uav*/state" "rt/apiary/uav*/report" "rt/apiary/uav*/plan"
           "rt/apiary/planner/status" "rt/apiary/formation/request" "rt/apiary/eval/result"
           "rt/apiary/workers/announce") ;;
    agent)
      [[ "$2" =~ ^[0-9]+$ ]] || die "agent NAME = '$2': must be the UAV id (digits)"
      PUB=("rt/apiary/uav$2/state" "rt/apiary/uav$2/report")
      SUB=("rt/apiary/uav*/state" "rt/apiary/uav$2/plan" "rt/apiary/planner/status") ;;
    worker)
      [[ "$2" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || die "worker NAME = '$2': must be 1-64 of [A-Za-z0-9_-]"
      PUB=("rt/apiary/eval/result" "rt/apiary/workers/announce")
      SUB=("rt/apiary/eval/problem" "rt/apiary/workers/$2/batch") ;;
    station)
      PUB=("rt/apiary/formation/request")
      SUB=("rt/apiary/uav*/state" "rt/apiary/uav*/report" "rt/apiary/uav*/plan"
           "rt/apiary/planner/status" "rt/apiary/workers/announce") ;;
    *) die "ROLE = '$1': must be planner, station, agent or worker" ;;
  esac
}

# The certificate subject of an identity. The station's carries an OU chosen so that its
# participant GUID, whose first 48 bits DDS Security derives from the SHA-256 of the subject,
# is smaller than any other identity's (prefix 8000010f8c4b;
# tests/interop/cyclone/guid_prefix.py prints it): the smaller GUID begins the PKI-DH
# handshake, and a Cyclone DDS 0.10 station completes it only as the initiator (it cannot
# decode the DH+MODP-2048 public key Fast DDS 2.9 sends when Fast DDS begins,
# docs/ground-station.md). The CN is what Apiary's processes read.
subject_for() {  # subject_for IDENTITY
  if [ "$1" = station ]; then echo "/O=Apiary/OU=ground-175079/CN=station"; else echo "/O=Apiary/CN=$1"; fi
}

identity_name() {  # identity_name ROLE NAME
  case "$1" in
    planner | station) echo "$1" ;;
    agent) echo "agent$2" ;;
    worker) echo "worker-$2" ;;
  esac
}

issue() {  # issue DIR ROLE NAME
  local dir=$1 role=$2 name=${3:-}
  role_rules "$role" "$name"
  local id
  id=$(identity_name "$role" "$name")
  local out="$dir/$id" ca="$dir/ca"
  [ -f "$ca/identity_ca_key.pem" ] || die "$dir is not an Apiary security deployment (no ca/)"
  local tmp
  tmp=$(mktemp -d "$dir/.issue.XXXXXX")
  openssl ecparam -name prime256v1 -genkey -noout -out "$tmp/key.pem" 2> /dev/null
  chmod 600 "$tmp/key.pem"
  openssl req -new -sha256 -key "$tmp/key.pem" -out "$tmp/req.csr" -subj "$(subject_for "$id")" 2> /dev/null
  openssl x509 -req -sha256 -days "$days" -in "$tmp/req.csr" -CA "$ca/identity_ca_cert.pem" \
    -CAkey "$ca/identity_ca_key.pem" -CAcreateserial -out "$tmp/cert.pem" 2> /dev/null
  rm -f "$tmp/req.csr"
  local subject not_before not_after
  subject=$(subject_of "$tmp/cert.pem")
  not_before=$(date -u +%Y-%m-%dT%H:%M:%S -d '-1 day')
  not_after=$(date -u +%Y-%m-%dT%H:%M:%S -d "+$days days")
  {
    printf '<?xml version="1.0" encoding="UTF-8"?>\n<dds>\n  <permissions>\n'
    printf '    <grant name="%s">\n      <subject_name>%s</subject_name>\n' "$id" "$subject"
    printf '      <validity><not_before>%s</not_before><not_after>%s</not_after></validity>\n' \
      "$not_before" "$not_after"
    printf '      <allow_rule>\n'
    printf '        <domains><id_range><min>0</min><max>%d</max></id_range></domains>\n' "$domain_max"
    printf '        <publish>\n'; topics_xml "${PUB[@]}"; printf '        </publish>\n'
    printf '        <subscribe>\n'; topics_xml "${SUB[@]}"; printf '        </subscribe>\n'
    printf '      </allow_rule>\n      <default>DENY</default>\n    </grant>\n'
    printf '  </permissions>\n</dds>\n'
  } > "$tmp/permissions.xml"
  sign_doc "$ca" "$tmp/permissions.xml" "$tmp/permissions.p7s"
  cp "$ca/identity_ca_cert.pem" "$tmp/identity_ca.pem"
  cp "$ca/permissions_ca_cert.pem" "$tmp/permissions_ca.pem"
  cp "$dir/governance.p7s" "$tmp/governance.p7s"
  rm -rf "$out"
  mv "$tmp" "$out"
  chmod 700 "$out"
  echo "$out"
}

write_governance() {  # write_governance DIR
  # Every participant must authenticate; every topic is access-controlled, and its data,
  # discovery and liveliness are encrypted (AES-GCM). The RTPS header is not protected
  # separately; the submessage metadata only with --metadata-protection SIGN or ENCRYPT.
  cat > "$1/governance.xml" << EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds>
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>$domain_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$metadata</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign_doc "$1/ca" "$1/governance.xml" "$1/governance.p7s"
}

cmd=${1:-}
shift || true
case "$cmd" in
  create)
    dir=${1:-}
    [ -n "$dir" ] || die "create: DIR is required"
    shift
    uavs="" workers=""
    while [ $# -gt 0 ]; do
      case "$1" in
        --uavs) uavs=${2:-}; shift 2 ;;
        --workers) workers=${2:-}; shift 2 ;;
        --days) days=${2:-}; shift 2 ;;
        --metadata-protection) metadata=${2:-}; shift 2 ;;
        *) die "create: unknown option '$1'" ;;
      esac
    done
    [[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || die "--days = '$days': must be an integer >= 1"
    [ -n "$uavs" ] || die "create: --uavs is required (comma-separated UAV ids)"
    case "$metadata" in
      NONE | SIGN | ENCRYPT) ;;
      *) die "--metadata-protection = '$metadata': must be NONE, SIGN or ENCRYPT" ;;
    esac
    [ ! -e "$dir" ] || die "DIR = '$dir': exists; a new deployment needs a new directory"
    mkdir -p "$dir/ca"
    chmod 700 "$dir/ca"
    make_ca "$dir/ca" identity_ca
    make_ca "$dir/ca" permissions_ca
    write_governance "$dir"
    issue "$dir" planner > /dev/null
    issue "$dir" station > /dev/null
    IFS=, read -r -a ids <<< "$uavs"
    for u in "${ids[@]}"; do issue "$dir" agent "$u" > /dev/null; done
    if [ -n "$workers" ]; then
      IFS=, read -r -a names <<< "$workers"
      for w in "${names[@]}"; do issue "$dir" worker "$w" > /dev/null; done
    fi
    echo "apiary-security: deployment in $dir: $(cd "$dir" && ls -d -- */ | grep -v '^ca/$' | tr -d / | tr '\n' ' ')"
    ;;
  issue)
    [ $# -ge 2 ] || die "issue: DIR ROLE [NAME] required"
    dir=$1 role=$2 name=${3:-}
    shift 2
    [ $# -gt 0 ] && shift
    while [ $# -gt 0 ]; do
      case "$1" in
        --days) days=${2:-}; shift 2 ;;
        *) die "issue: unknown option '$1'" ;;
      esac
    done
    [[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || die "--days = '$days': must be an integer >= 1"
    issue "$dir" "$role" "$name"
    ;;
  *)
    sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
    [ "$cmd" = "-h" ] || [ "$cmd" = "--help" ] || exit 2
    ;;
esac
