#!/usr/bin/env bash
# Makes everything DDS Security needs for one gustguard deployment, with openssl, into OUTDIR
# (created, mode 0700; never inside the source tree's tracked files: use the run's directory or
# the build's), and checks each piece before it is used (docs/security.md):
#
#   deploy/security/make-certs.sh OUTDIR [--days N] [--force] [--forged] [--protection P]
#                                 [--host H=SVC[,SVC...]]...
#   deploy/security/make-certs.sh --check OUTDIR [--services SVC[,SVC...]]
#                                                    checks what is there (exit 1 if anything fails)
#   (--out OUTDIR is the same as OUTDIR.)
#
#   OUTDIR/identity_ca.pem, permissions_ca.pem   the two CAs' certificates (their keys are in
#                                                OUTDIR/private/, needed only to sign more)
#   OUTDIR/<name>/cert.pem, key.pem              one identity per participant, subject
#                                                "CN=<name>,O=gustguard"
#   OUTDIR/<name>/permissions.p7s                its grant, signed by the permissions CA
#   OUTDIR/governance.p7s                        the domain's rules, signed by the permissions CA
#   OUTDIR/forged/                               with --forged: what an attacker could make
#   OUTDIR/hosts/H/                              with --host H=SVC,...: the bundle to copy to
#                                                host H: both CA certificates, governance.p7s,
#                                                and SVC/ of its services only (no CA key, no
#                                                other service's key); H/bundle.txt lists them
#
# Names: plant indi nmpc standby bound logger top gustsensor (the services, the standby worker,
# the monitor and the gust sensor) and rogue, a valid identity whose grant lets it read every
# topic and publish none.
# --forged adds forged/, two identities the rogue tool tries: forged/selfsigned ("CN=indi" from a
# CA of its own, unknown to everyone, with a copy of indi's real grant) and forged/overreach (the
# rogue's real identity, but a grant that allows everything, signed by a permissions CA of its
# own, with a governance to match).
#
# Two CAs, not one: the identity CA says who a participant is, the permissions CA what it may do;
# a key that signs identities cannot then also widen grants. Both are ECDSA P-256 (Fast DDS's
# PKI-DH takes P-256 or RSA-2048), certificates SHA-256. --days (default 30) bounds every
# certificate and grant; --force replaces an existing OUTDIR's material. --protection sets what
# the governance protects (docs/security.md, "What is protected"; the benchmark compares them):
#   default    command and plan encrypted (payload and submessage), every RTPS message signed
#              (so no one without a session key can inject or alter anything), discovery and
#              liveliness encrypted;
#   submessage as default, but each submessage of every other topic signed instead of each
#              message;
#   minimal    only the command and plan payloads encrypted, nothing signed;
#   full       every topic encrypted (payload and submessage), every RTPS message signed;
#   none       authentication and access control only, nothing protected: the benchmark's
#              baseline for what the cryptography costs; never for a run (a raw packet can
#              forge any sample).
# --host (repeatable; on new material, or on OUTDIR's existing material without --force) writes
# one bundle per host (docs/security.md, "Several hosts"). --check verifies the CAs, the
# governance and the identities of --services (those a host runs), else those of the bundle's
# bundle.txt, else every one (plant ... top, rogue).
# Exit codes: 0 done, 1 openssl failed or a check did not pass, 2 bad arguments.
set -euo pipefail
usage() { sed -n '2,50p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
out="" days=30 force=0 forged=0 check_only=0 protection=default check_services=""
host_names=()
declare -A host_of=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out|--host|--services)
      [ $# -ge 2 ] || { echo "make-certs.sh: $1 needs a value" >&2; exit 2; } ;;
  esac
  case "$1" in
    --out) [ -z "$out" ] || { echo "make-certs.sh: one OUTDIR only ('$out', then '$2')" >&2; exit 2; }
       out=$2; shift 2 ;;
    --host)
      h=${2%%=*} list=${2#*=}
      [[ $2 == *=* ]] && [[ $h =~ ^[A-Za-z0-9][A-Za-z0-9._-]*$ ]] && [ -n "$list" ] ||
        { echo "make-certs.sh: --host takes HOST=SVC[,SVC...], not '$2'" >&2; exit 2; }
      [ -z "${host_of[$h]:-}" ] || { echo "make-certs.sh: --host $h given twice" >&2; exit 2; }
      host_names+=("$h"); host_of[$h]=$list; shift 2 ;;
    --services) check_services=$2; shift 2 ;;
    --days) days=${2:-}; shift 2 ;;
    --force) force=1; shift ;;
    --forged) forged=1; shift ;;
    --check) check_only=1; shift ;;
    --protection) protection=${2:-}; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "make-certs.sh: unknown option '$1'" >&2; usage ;;
    *) [ -z "$out" ] || { echo "make-certs.sh: one OUTDIR only ('$out', then '$1')" >&2; exit 2; }
       out=$1; shift ;;
  esac
done
[ -n "$out" ] || usage
case "$protection" in default|submessage|minimal|full|none) ;;
  *) echo "make-certs.sh: --protection takes default, submessage, minimal, full or none, not '$protection'" >&2; exit 2 ;;
esac
[[ $days =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] && [ "$days" -le 3650 ] ||
  { echo "make-certs.sh: --days takes 1..3650, not '$days'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-certs.sh: openssl is not installed (deploy/install-deps.sh)" >&2; exit 1; }
# The names --host and --services may give.
known_names=" plant indi nmpc standby bound logger top gustsensor rogue "
check_names() {  # check_names OPTION LIST
  local n names
  IFS=, read -r -a names <<< "$2"
  [ ${#names[@]} -gt 0 ] || { echo "make-certs.sh: $1: no service named" >&2; exit 2; }
  for n in "${names[@]}"; do
    [[ $known_names == *" $n "* ]] ||
      { echo "make-certs.sh: $1: '$n' is not one of:$known_names" >&2; exit 2; }
  done
}
for h in "${host_names[@]}"; do check_names "--host $h" "${host_of[$h]}"; done
[ -z "$check_services" ] || check_names --services "$check_services"
[ -z "$check_services" ] || [ $check_only = 1 ] ||
  { echo "make-certs.sh: --services is for --check (--host H=SVC,... makes bundles)" >&2; exit 2; }
bundles_only=0
if [ $check_only = 1 ]; then
  [ -d "$out" ] || { echo "make-certs.sh: --check: no directory $out" >&2; exit 2; }
  [ ${#host_names[@]} = 0 ] || { echo "make-certs.sh: --host makes bundles, not with --check" >&2; exit 2; }
elif [ -e "$out/governance.p7s" ] && [ $force = 0 ]; then
  if [ ${#host_names[@]} -gt 0 ]; then
    bundles_only=1  # the bundles of the existing material
  else
    echo "make-certs.sh: $out already holds DDS Security material (--force to replace it)" >&2; exit 2
  fi
fi
umask 077
mkdir -p "$out"
out=$(cd "$out" && pwd)
tmp=$(mktemp -d)
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; rm -rf "$tmp"; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "make-certs.sh: failed: $failed" >&2; fi' EXIT

# Who may publish and subscribe to what (docs/security.md, "Who may publish what"). Every service
# may read every status topic; each writes its own. Topic names: architecture.md, "Topics".
services=(plant indi nmpc standby bound logger top gustsensor)
declare -A pub sub
pub[plant]="gustguard/state gustguard/truth gustguard/status/plant"
sub[plant]="gustguard/command gustguard/status/*"
pub[indi]="gustguard/command gustguard/residue gustguard/estimate gustguard/status/indi"
sub[indi]="gustguard/state gustguard/plan gustguard/status/*"
pub[nmpc]="gustguard/plan gustguard/status/nmpc"
sub[nmpc]="gustguard/state gustguard/bound gustguard/estimate gustguard/gust_report gustguard/command gustguard/status/*"
pub[standby]="gustguard/plan gustguard/status/standby"
sub[standby]="gustguard/state gustguard/bound gustguard/estimate gustguard/gust_report gustguard/command gustguard/status/*"
pub[bound]="gustguard/bound gustguard/status/bound"
sub[bound]="gustguard/residue gustguard/status/*"
# The gust sensor ahead of the wing (preview_nmpc): the only writer of its reports.
pub[gustsensor]="gustguard/gust_report gustguard/status/gustsensor"
sub[gustsensor]="gustguard/state gustguard/status/*"
pub[logger]="gustguard/status/logger"
sub[logger]="gustguard/*"
pub[top]=""
sub[top]="gustguard/*"
pub[rogue]=""
sub[rogue]="gustguard/*"
pub[overreach]="*"
sub[overreach]="*"

die() { echo "make-certs.sh: $*" >&2; exit 1; }
ossl() {  # openssl, its chatter kept for the error message
  openssl "$@" 2> "$tmp/err" || { cat "$tmp/err" >&2; die "openssl $1 failed"; }
}
new_key() { ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1"; }
# new_ca KEY CERT CN [KEY_USAGE]: the permissions CA signs documents itself (S/MIME checks the
# signer's digitalSignature usage).
new_ca() {
  new_key "$1"
  ossl req -x509 -new -key "$1" -sha256 -days "$days" -subj "/O=gustguard/CN=$3" -out "$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,${4:-keyCertSign,cRLSign}"
}
# new_identity DIR NAME CA_CERT CA_KEY
new_identity() {
  mkdir -p "$1"
  new_key "$1/key.pem"
  ossl req -new -key "$1/key.pem" -subj "/O=gustguard/CN=$2" -out "$tmp/$2.csr"
  printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' > "$tmp/ext"
  ossl x509 -req -in "$tmp/$2.csr" -CA "$3" -CAkey "$4" -CAcreateserial -CAserial "$tmp/serial" \
    -sha256 -days "$days" -extfile "$tmp/ext" -out "$1/cert.pem"
}
subject_of() {  # the subject as Fast DDS compares it (RFC 2253)
  openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'
}
# S/MIME, clear-text signed by a permissions CA, as the DDS Security spec and Fast DDS want it.
sign() { ossl smime -sign -in "$1" -text -out "$2" -signer "$3" -inkey "$4"; }
topics_xml() {
  local - t
  set -f  # the topic expressions are fnmatch patterns, not file names
  for t in $1; do printf '            <topic>%s</topic>\n' "$t"; done
}
# permissions_xml NAME SUBJECT: the grant of one participant, every domain, default DENY.
permissions_xml() {
  local now_s end_s
  # Fast DDS reads the dates as local time; a day's margin each side covers any time zone.
  now_s=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
  end_s=$(date -u -d "+$((days - 1)) days" +%Y-%m-%dT%H:%M:%S)
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="gustguard.$1">
      <subject_name>$2</subject_name>
      <validity>
        <not_before>$now_s</not_before>
        <not_after>$end_s</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
  if [ -n "${pub[$1]}" ]; then
    printf '        <publish>\n          <topics>\n%s\n          </topics>\n        </publish>\n' "$(topics_xml "${pub[$1]}")"
  fi
  if [ -n "${sub[$1]}" ]; then
    printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n        </subscribe>\n' "$(topics_xml "${sub[$1]}")"
  fi
  cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}
# topic_rule EXPR METADATA DATA DISCOVERY
topic_rule() {
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>$4</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>$3</data_protection_kind>
        </topic_rule>
EOF
}
# The domain's rules: no unauthenticated participant, join and every endpoint checked against
# the grants, discovery and liveliness encrypted; what else is protected: --protection.
governance_xml() {
  local rtps=SIGN ctl_meta=ENCRYPT ctl_data=ENCRYPT other_meta=NONE other_data=NONE disc=ENCRYPT
  case "$protection" in
    submessage) rtps=NONE other_meta=SIGN ;;
    minimal) rtps=NONE ctl_meta=NONE ;;
    full) other_meta=ENCRYPT other_data=ENCRYPT ;;
    none) rtps=NONE ctl_meta=NONE ctl_data=NONE disc=NONE ;;
  esac
  local tdisc=true
  if [ $disc = NONE ]; then tdisc=false; fi
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- gustguard governance, protection "$protection" (deploy/security/make-certs.sh) -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$disc</discovery_protection_kind>
      <liveliness_protection_kind>$disc</liveliness_protection_kind>
      <rtps_protection_kind>$rtps</rtps_protection_kind>
      <topic_access_rules>
$(topic_rule gustguard/command $ctl_meta $ctl_data "$tdisc")
$(topic_rule gustguard/plan $ctl_meta $ctl_data "$tdisc")
$(topic_rule "*" $other_meta $other_data "$tdisc")
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}
check_signed() {  # check_signed P7S CA_CERT: the signature holds and the content is a DDS doc
  openssl smime -verify -in "$1" -CAfile "$2" -text -out "$tmp/content" 2> "$tmp/err" ||
    { cat "$tmp/err" >&2; die "$1: signature does not verify against $2"; }
  grep -q '<dds' "$tmp/content" || die "$1: the signed content is not a DDS Security document"
}
check_identity() {  # check_identity DIR CA_CERT NAME
  openssl verify -CAfile "$2" "$1/cert.pem" > "$tmp/err" 2>&1 ||
    { cat "$tmp/err" >&2; die "$1/cert.pem does not verify against $2"; }
  # The key is the certificate's: same public key.
  [ "$(openssl pkey -in "$1/key.pem" -pubout 2>/dev/null)" = "$(openssl x509 -in "$1/cert.pem" -noout -pubkey)" ] ||
    die "$1/key.pem is not the key of $1/cert.pem"
  [ "$(subject_of "$1/cert.pem")" = "CN=$3,O=gustguard" ] || die "$1/cert.pem: subject is not CN=$3,O=gustguard"
}

# check_all [NAMES]: the CAs, the governance and the identities NAMES (space-separated; default
# every service and the rogue), then the forged ones if there are any.
check_all() {
  local n f=$out/forged names=${1:-"${services[*]} rogue"}
  for n in identity_ca permissions_ca; do
    openssl x509 -in "$out/$n.pem" -noout -checkend 3600 > /dev/null 2>&1 ||
      die "$out/$n.pem is missing, unreadable or expires within the hour"
  done
  check_signed "$out/governance.p7s" "$out/permissions_ca.pem"
  local missing=""
  for n in $names; do [ -d "$out/$n" ] || missing+="${missing:+, }'$n'"; done
  [ -z "$missing" ] ||
    die "$out holds no identity of $missing (a host's bundle holds its own services only: make-certs.sh --host H=SVC,...)"
  for n in $names; do
    check_identity "$out/$n" "$out/identity_ca.pem" "$n"
    check_signed "$out/$n/permissions.p7s" "$out/permissions_ca.pem"
  done
  [ -d "$f" ] || return 0
  check_identity "$f/selfsigned" "$f/selfsigned_identity_ca.pem" indi
  openssl verify -CAfile "$out/identity_ca.pem" "$f/selfsigned/cert.pem" > /dev/null 2>&1 &&
    die "forged/selfsigned/cert.pem verifies against the real identity CA"
  check_signed "$f/overreach/permissions.p7s" "$f/overreach_permissions_ca.pem"
  openssl smime -verify -in "$f/overreach/permissions.p7s" -CAfile "$out/permissions_ca.pem" \
    -text -out /dev/null > /dev/null 2>&1 &&
    die "forged/overreach/permissions.p7s verifies against the real permissions CA"
  return 0
}
# write_bundle HOST LIST: OUTDIR/hosts/HOST, what HOST needs to run LIST and nothing else.
write_bundle() {
  local h=$1 b=$out/hosts/$1 n names
  IFS=, read -r -a names <<< "$2"
  rm -rf "$b"
  mkdir -p "$b"
  cp "$out/identity_ca.pem" "$out/permissions_ca.pem" "$out/governance.p7s" "$b/"
  for n in "${names[@]}"; do
    mkdir -p "$b/$n"
    cp "$out/$n/cert.pem" "$out/$n/key.pem" "$out/$n/permissions.p7s" "$b/$n/"
  done
  printf 'services=%s\n' "$2" > "$b/bundle.txt"
  # The bundle checks on its own, as the host will check it.
  (out=$b; check_all "${names[*]}")
}
write_bundles() {
  local h
  for h in "${host_names[@]}"; do
    write_bundle "$h" "${host_of[$h]}"
    echo "make-certs.sh: $out/hosts/$h: the bundle of ${host_of[$h]} (no other key)" >&2
  done
}

if [ $check_only = 1 ]; then
  if [ -n "$check_services" ]; then
    names=${check_services//,/ }
  elif [ -f "$out/bundle.txt" ]; then
    names=$(sed -n 's/^services=//p' "$out/bundle.txt" | tr , ' ')
  else
    names="${services[*]} rogue"
  fi
  check_all "$names"
  echo "make-certs.sh: $out: the CAs, the governance and $names checked" >&2
  exit 0
fi
if [ $bundles_only = 1 ]; then
  check_all
  write_bundles
  exit 0
fi

# The deployment's CAs and identities.
rm -rf "$out/private" "$out/forged" "$out/hosts"
mkdir -p "$out/private"
chmod 700 "$out" "$out/private"
new_ca "$out/private/identity_ca.key" "$out/identity_ca.pem" "gustguard identity CA"
new_ca "$out/private/permissions_ca.key" "$out/permissions_ca.pem" "gustguard permissions CA" \
  digitalSignature,keyCertSign,cRLSign
governance_xml > "$out/governance.xml"
sign "$out/governance.xml" "$out/governance.p7s" "$out/permissions_ca.pem" "$out/private/permissions_ca.key"
for n in "${services[@]}" rogue; do
  new_identity "$out/$n" "$n" "$out/identity_ca.pem" "$out/private/identity_ca.key"
  permissions_xml "$n" "$(subject_of "$out/$n/cert.pem")" > "$out/$n/permissions.xml"
  sign "$out/$n/permissions.xml" "$out/$n/permissions.p7s" "$out/permissions_ca.pem" "$out/private/permissions_ca.key"
done

# What an attacker could make: indi's name on an identity from a CA of its own, with indi's
# real (copied) grant; the rogue's real identity with a grant it signed itself (a permissions CA
# and a governance of its own).
if [ $forged = 1 ]; then
  f=$out/forged
  mkdir -p "$f/private" "$f/overreach"
  new_ca "$f/private/identity_ca.key" "$f/selfsigned_identity_ca.pem" "gustguard identity CA"
  new_identity "$f/selfsigned" indi "$f/selfsigned_identity_ca.pem" "$f/private/identity_ca.key"
  cp "$out/indi/permissions.p7s" "$f/selfsigned/permissions.p7s"
  new_ca "$f/private/permissions_ca.key" "$f/overreach_permissions_ca.pem" "gustguard permissions CA" \
    digitalSignature,keyCertSign,cRLSign
  cp "$out/rogue/cert.pem" "$out/rogue/key.pem" "$f/overreach/"
  permissions_xml overreach "$(subject_of "$out/rogue/cert.pem")" > "$f/overreach/permissions.xml"
  sign "$f/overreach/permissions.xml" "$f/overreach/permissions.p7s" "$f/overreach_permissions_ca.pem" "$f/private/permissions_ca.key"
  sign "$out/governance.xml" "$f/overreach/governance.p7s" "$f/overreach_permissions_ca.pem" "$f/private/permissions_ca.key"
fi

# Checked before anything uses them.
check_all
write_bundles
echo "make-certs.sh: $out: identity and permissions CAs, ${services[*]} rogue$([ $forged = 1 ] && echo ', forged/{selfsigned,overreach}'); all checked" >&2
