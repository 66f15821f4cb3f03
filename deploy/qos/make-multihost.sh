#!/usr/bin/env bash
# Writes the Fast DDS profile of one host of a multi-host run (stdout), from the templates beside
# this script, with the data_writer / data_reader profiles of loopback.xml spliced in (one source
# for the QoS the services ask for by name).
#
#   make-multihost.sh --self ADDR --peer ADDR [--peer ADDR ...]   initial peers (no server)
#   make-multihost.sh --self ADDR --server SADDR[:PORT]            client of a Discovery Server
#   make-multihost.sh --self SADDR --as-server [--port PORT]       the Discovery Server's profile
#
# ADDR is this host's IPv4 address on the interface that carries the run (the only one its
# participants use), each --peer another host's; PORT defaults to 11811. A profile is per host:
# write one on each host (or one per address) and start that host's services with
# FASTRTPS_DEFAULT_PROFILES_FILE=FILE. Nothing in it uses multicast or shared memory.
# The Discovery Server (server id 0, one per run: it ignores the domain id) runs on the host that
# owns SADDR:  fast-discovery-server -i 0 -l SADDR -p PORT -x server.xml (Debian's fastdds-tools;
# deploy/launch/discovery.sh says why not `fastdds discovery`)
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "make-multihost.sh: failed: $failed" >&2; fi' EXIT
here=$(cd "$(dirname "$0")" && pwd)
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "make-multihost.sh: $*" >&2; exit 2; }
self="" server="" port=11811 as_server=0 port_given=0
peers=()
while [ $# -gt 0 ]; do
  case "$1" in
    --self|--peer|--server|--port) [ $# -ge 2 ] || die "$1 needs a value" ;;
  esac
  case "$1" in
    --self) self=$2; shift 2 ;;
    --peer) peers+=("$2"); shift 2 ;;
    --server) server=$2; shift 2 ;;
    --as-server) as_server=1; shift ;;
    --port) port=$2; port_given=1; shift 2 ;;
    -h|--help) usage ;;
    *) echo "make-multihost.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
is_ipv4() {
  [[ $1 =~ ^([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})$ ]] || return 1
  local i; for i in 1 2 3 4; do [ "${BASH_REMATCH[$i]}" -le 255 ] || return 1; done
}
is_port() { [[ $1 =~ ^[0-9]{1,5}$ ]] && [ "$1" -ge 1 ] && [ "$1" -le 65535 ]; }

[ -n "$self" ] || usage
is_ipv4 "$self" || die "--self '$self' is not an IPv4 address"
modes=$(( ${#peers[@]} > 0 ? 1 : 0 ))
[ -n "$server" ] && modes=$((modes + 1))
[ $as_server = 1 ] && modes=$((modes + 1))
[ $modes = 1 ] || die "give exactly one of --peer ADDR..., --server SADDR[:PORT], --as-server"
[ $port_given = 1 ] && [ $as_server = 0 ] && die "--port goes with --as-server (clients: --server SADDR:PORT)"
for p in "${peers[@]}"; do
  is_ipv4 "$p" || die "--peer '$p' is not an IPv4 address"
  [ "$p" != "$self" ] || die "--peer $p is --self (this host's own address is always a peer)"
done
if [ -n "$server" ]; then
  case "$server" in *:*) port=${server##*:}; server=${server%:*} ;; esac
  is_ipv4 "$server" || die "--server '$server' is not an IPv4 address"
fi
is_port "$port" || die "port '$port' is not a UDP port"

# The data profiles: every element of loopback.xml after its transport descriptors except the
# participant profiles (each with the comment and blank lines just before it). Each must keep
# data-sharing off (it would go through /dev/shm, which does not cross hosts).
data_profiles() {
  local f=$here/loopback.xml
  awk '
    /<\/transport_descriptors>/ { f = 1; next }
    !f { next }
    /<\/profiles>/ { printf "%s", pending; exit }
    skip { if (/<\/participant>/) skip = 0; next }
    incomment { pending = pending $0 "\n"; if (/-->/) incomment = 0; next }
    /^[ \t]*$/ { pending = pending "\n"; next }
    /^[ \t]*<!--/ { pending = pending $0 "\n"; if (!/-->/) incomment = 1; next }
    /^[ \t]*<participant[ >]/ { pending = ""; skip = 1; next }
    { printf "%s%s\n", pending, $0; pending = "" }
  ' "$f" | sed '1{/^$/d}'
}
profiles=$(data_profiles)
n_entities=$(grep -cE '<data_(writer|reader) ' <<< "$profiles" || true)
n_off=$(grep -c '<data_sharing><kind>OFF</kind></data_sharing>' <<< "$profiles" || true)
grep -q 'profile_name="gg.lockstep"' <<< "$profiles" || die "no gg.lockstep profile in $here/loopback.xml"
if grep -q '<participant' <<< "$profiles"; then die "$here/loopback.xml: a participant profile was not left out"; fi
[ "$n_entities" = "$n_off" ] || die "$here/loopback.xml: $n_entities data profiles, $n_off with data-sharing off"

if [ $as_server = 1 ]; then template=$here/discovery-server.xml.in
elif [ -n "$server" ]; then template=$here/multihost-discovery-server.xml.in
else template=$here/multihost-peers.xml.in; fi

peer_lines=""
for p in "${peers[@]}"; do
  peer_lines+="            <locator><udpv4><address>$p</address></udpv4></locator>"$'\n'
done
export GG_PEERS=$peer_lines GG_DATA=$profiles
out=$(awk -v self="$self" -v server="$server" -v port="$port" -v gen="$(basename "$template")" '
  NR == 2 { print "<!-- Generated from deploy/qos/" gen " by make-multihost.sh; edit the template, not this file. -->" }
  /^@PEER_LOCATORS@$/ { printf "%s", ENVIRON["GG_PEERS"]; next }
  /^@DATA_PROFILES@$/ { print ENVIRON["GG_DATA"]; next }
  { gsub(/@SELF@/, self); gsub(/@SERVER_PORT@/, port); gsub(/@SERVER@/, server); print }
' "$template")
# A template line the script did not fill would give Fast DDS an address it cannot parse.
if grep -q '@[A-Z_]*@' <<< "$out"; then die "unfilled placeholder in $template"; fi
printf '%s\n' "$out"
