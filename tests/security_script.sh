#!/usr/bin/env bash
# scripts/apiary-security.sh: a deployment whose documents verify against its CAs, whose
# grants name each certificate's subject exactly, with private keys kept private; issuing
# and rotating one identity; clear errors for bad arguments. Usage: security_script.sh SRC
set -euo pipefail
src=$1
pki=$src/scripts/apiary-security.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

dep=$tmp/dep
"$pki" create "$dep" --uavs 1,2 --workers w1 > "$tmp/out"
grep -q "agent1 agent2 planner station worker-w1" "$tmp/out" || fail "identities: $(cat "$tmp/out")"
for id in planner station agent1 agent2 worker-w1; do
  d=$dep/$id
  for f in identity_ca.pem permissions_ca.pem governance.p7s cert.pem key.pem permissions.p7s; do
    [ -f "$d/$f" ] || fail "$id: no $f"
  done
  [ "$(stat -c %a "$d/key.pem")" = 600 ] || fail "$id: key.pem is not mode 600"
  openssl verify -CAfile "$d/identity_ca.pem" "$d/cert.pem" > /dev/null || fail "$id: certificate does not verify"
  for doc in governance permissions; do
    openssl smime -verify -in "$d/$doc.p7s" -CAfile "$d/permissions_ca.pem" -text -out "$tmp/$doc.xml" \
      2> /dev/null || fail "$id: $doc.p7s does not verify against the permissions CA"
  done
  subject=$(openssl x509 -noout -subject -nameopt RFC2253 -in "$d/cert.pem" | sed 's/^subject=//')
  grep -qF "<subject_name>$subject</subject_name>" "$tmp/permissions.xml" \
    || fail "$id: the grant does not name '$subject'"
done
# The station's GUID is the smallest: it begins every handshake (a Cyclone DDS station must,
# docs/ground-station.md).
first=$(python3 "$src/tests/interop/cyclone/guid_prefix.py" "$dep"/*/cert.pem | sort | head -n 1)
case "$first" in *"/station/cert.pem") ;; *) fail "the station's GUID is not the smallest: $first" ;; esac
grep -q "<metadata_protection_kind>NONE<" "$dep/governance.xml" || fail "default metadata protection is not NONE"
"$pki" create "$tmp/signed" --uavs 1 --metadata-protection SIGN > /dev/null
grep -q "<metadata_protection_kind>SIGN<" "$tmp/signed/governance.xml" || fail "--metadata-protection SIGN"
# An agent may publish only its own UAV's topics.
openssl smime -verify -in "$dep/agent2/permissions.p7s" -CAfile "$dep/agent2/permissions_ca.pem" -text \
  -out "$tmp/a2.xml" 2> /dev/null
sed -n '/<publish>/,/<\/publish>/p' "$tmp/a2.xml" > "$tmp/a2pub"
grep -q "rt/apiary/uav2/state" "$tmp/a2pub" || fail "agent2 may not publish its state"
grep -q "uav1\|uav\*" "$tmp/a2pub" && fail "agent2 may publish another UAV's topics"
# Issue a new identity and rotate one: the rotated one gets a new key, same CA.
"$pki" issue "$dep" worker w2 > /dev/null
[ -f "$dep/worker-w2/cert.pem" ] || fail "issue worker w2"
old=$(sha256sum < "$dep/agent1/key.pem")
"$pki" issue "$dep" agent 1 > /dev/null
[ "$(sha256sum < "$dep/agent1/key.pem")" != "$old" ] || fail "agent1's key was not rotated"
openssl verify -CAfile "$dep/agent1/identity_ca.pem" "$dep/agent1/cert.pem" > /dev/null || fail "rotated cert"
ls -a "$dep" | grep -q '^\.issue' && fail "a temporary directory was left behind"
# Bad arguments.
expect_error() {  # expect_error "message part" cmd...
  local want=$1; shift
  if "$@" > "$tmp/o" 2> "$tmp/e"; then fail "expected failure: $*"; fi
  grep -qF -- "$want" "$tmp/e" || { cat "$tmp/e"; fail "missing '$want'"; }
}
expect_error "exists; a new deployment needs a new directory" "$pki" create "$dep" --uavs 1
expect_error "ROLE = 'pilot': must be planner, station, agent or worker" "$pki" issue "$dep" pilot x
expect_error "agent NAME = 'x1': must be the UAV id (digits)" "$pki" issue "$dep" agent x1
expect_error "is not an Apiary security deployment" "$pki" issue "$tmp" worker w9
expect_error "--uavs is required" "$pki" create "$tmp/new"
expect_error "--metadata-protection = 'sign': must be NONE, SIGN or ENCRYPT" "$pki" create "$tmp/new" --uavs 1 \
  --metadata-protection sign
echo "security script: ok"
