#!/usr/bin/env bash
# Writes (stdout) a Fast DDS profile file that is BASE with DDS Security switched on for one
# participant: every <participant> profile of BASE gets the properties of the PKI-DH
# authentication, Access-Permissions and AES-GCM-GMAC plugins, with NAME's identity and grant
# from CERTDIR (made by make-certs.sh). Transports, discovery and the data profiles stay BASE's,
# so the loopback, UDP-only and multi-host profiles all have a secure variant.
#
#   deploy/security/secure-profile.sh CERTDIR NAME BASE.xml > NAME.xml
#
# Exit codes: 0 written, 2 a file is missing or BASE has no participant profile.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "secure-profile.sh: failed: $failed" >&2; fi' EXIT
[ $# = 3 ] || { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
certs=$1 name=$2 base=$3
die() { echo "secure-profile.sh: $*" >&2; exit 2; }
[ -d "$certs" ] || die "no certificate directory $certs (deploy/security/make-certs.sh)"
certs=$(cd "$certs" && pwd)
[ -f "$base" ] || die "no profile file $base"
# The forged identities of make-certs.sh have their own governance and CAs.
gov=$certs/governance.p7s perm_ca=$certs/permissions_ca.pem id_ca=$certs/identity_ca.pem
case "$name" in
  forged/overreach) gov=$certs/forged/overreach/governance.p7s perm_ca=$certs/forged/overreach_permissions_ca.pem ;;
  forged/selfsigned) id_ca=$certs/forged/selfsigned_identity_ca.pem ;;
esac
for f in "$id_ca" "$perm_ca" "$gov" "$certs/$name/cert.pem" "$certs/$name/key.pem" "$certs/$name/permissions.p7s"; do
  [ -f "$f" ] || die "$f is missing (deploy/security/make-certs.sh $certs)"
done
grep -q '<rtps>' "$base" || die "$base: no <participant><rtps> profile to secure"
prop() { printf '<property><name>%s</name><value>%s</value></property>' "$1" "$2"; }
policy="<propertiesPolicy><properties>"
policy+=$(prop dds.sec.auth.plugin builtin.PKI-DH)
policy+=$(prop dds.sec.auth.builtin.PKI-DH.identity_ca "file://$id_ca")
policy+=$(prop dds.sec.auth.builtin.PKI-DH.identity_certificate "file://$certs/$name/cert.pem")
policy+=$(prop dds.sec.auth.builtin.PKI-DH.private_key "file://$certs/$name/key.pem")
policy+=$(prop dds.sec.access.plugin builtin.Access-Permissions)
policy+=$(prop dds.sec.access.builtin.Access-Permissions.permissions_ca "file://$perm_ca")
policy+=$(prop dds.sec.access.builtin.Access-Permissions.governance "file://$gov")
policy+=$(prop dds.sec.access.builtin.Access-Permissions.permissions "file://$certs/$name/permissions.p7s")
policy+=$(prop dds.sec.crypto.plugin builtin.AES-GCM-GMAC)
policy+="</properties></propertiesPolicy>"
note="<!-- DDS Security for '$name' ($certs), added to $base by deploy/security/secure-profile.sh -->"
# After the XML declaration, which must come first; sed's replacement needs & escaped.
sed -e "1{/^<?xml/!s|^|$note\\n|}" -e "1{/^<?xml/s|\$|\\n$note|}" \
  -e "s|<rtps>|<rtps>${policy//&/\\&}|" "$base"
