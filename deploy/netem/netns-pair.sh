#!/usr/bin/env bash
# Two network namespaces joined by a veth pair: "two hosts" on one machine, for the tests, the
# link emulator and the latency experiment (docs/latency.md). Needs root and `ip netns`.
#
#   netns-pair.sh up NS_A NS_B [--dev-a DEV] [--dev-b DEV] [--addr-a A/PLEN] [--addr-b B/PLEN]
#       creates NS_A and NS_B (loopback up), a veth pair between them (defaults: gg<hash>a and
#       gg<hash>b, 198.51.100.1/24 in NS_A and .2/24 in NS_B), waits until both ends are up and
#       prints "DEV_A DEV_B". On failure it removes what it made and exits 1, or 3 when this
#       machine cannot make namespaces at all (ip netns add failed).
#   netns-pair.sh down NS [NS ...]
#       stops every process in each namespace (SIGTERM, SIGKILL after 3 s) and deletes it (its
#       veth end, its rules and qdiscs go with it). A namespace that is not there is no error.
#   netns-pair.sh reap PREFIX
#       removes the namespaces named PREFIX<pid>-... whose process <pid> is gone (what a killed
#       test or experiment left).
#
# The machine's own interface and rules are never touched: everything happens inside NS_A and
# NS_B. 198.51.100.0/24 is a documentation range (RFC 5737), on no real network.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "netns-pair.sh: failed: $failed" >&2; fi' EXIT
die() { echo "netns-pair.sh: $*" >&2; exit "${2:-1}"; }
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
[ $# -ge 1 ] || usage
[ "$(id -u)" = 0 ] || die "needs root (ip netns)" 3

alive() {  # a live process; a zombie is not
  local st
  st=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  st=${st##*) }
  [ "${st:0:1}" != Z ]
}

down() {
  local ns sig i pids
  for ns in "$@"; do
    ip netns list 2>/dev/null | awk '{print $1}' | grep -qxF -- "$ns" || continue
    for sig in TERM KILL; do
      for i in $(seq 30); do
        pids=$(ip netns pids "$ns" 2>/dev/null || true)
        [ -n "$pids" ] || break
        if [ "$i" = 1 ] || [ $sig = KILL ]; then kill -s $sig $pids 2>/dev/null || true; fi
        sleep 0.1
      done
    done
    ip netns del "$ns" 2>/dev/null || echo "netns-pair.sh: cannot delete namespace $ns" >&2
  done
}

cmd=$1; shift
case "$cmd" in
  up)
    [ $# -ge 2 ] || usage
    a=$1 b=$2; shift 2
    h=$(printf '%s %s' "$a" "$b" | cksum | awk '{printf "%08x", $1}')
    dev_a=gg${h}a dev_b=gg${h}b addr_a=198.51.100.1/24 addr_b=198.51.100.2/24
    while [ $# -gt 0 ]; do
      case "$1" in
        --dev-a) dev_a=$2; shift 2 ;;
        --dev-b) dev_b=$2; shift 2 ;;
        --addr-a) addr_a=$2; shift 2 ;;
        --addr-b) addr_b=$2; shift 2 ;;
        *) echo "netns-pair.sh: unknown argument '$1'" >&2; usage ;;
      esac
    done
    [ ${#dev_a} -le 15 ] && [ ${#dev_b} -le 15 ] || die "device names are at most 15 characters" 2
    for ns in "$a" "$b"; do
      ip netns list 2>/dev/null | awk '{print $1}' | grep -qxF -- "$ns" && die "namespace $ns exists already"
    done
    made=()
    fail() { [ ${#made[@]} = 0 ] || down "${made[@]}"; die "$*"; }
    for ns in "$a" "$b"; do
      out=$(ip netns add "$ns" 2>&1) || { [ ${#made[@]} = 0 ] || down "${made[@]}"; die "ip netns add $ns: $out" 3; }
      made+=("$ns")
    done
    out=$(ip link add "$dev_a" netns "$a" type veth peer name "$dev_b" netns "$b" 2>&1) ||
      fail "cannot create a veth pair: $out"
    for spec in "$a $dev_a $addr_a" "$b $dev_b $addr_b"; do
      read -r ns dev addr <<< "$spec"
      out=$({ ip -n "$ns" link set lo up && ip -n "$ns" addr add "$addr" dev "$dev" &&
              ip -n "$ns" link set "$dev" up; } 2>&1) || fail "$ns $dev $addr: $out"
    done
    # A fresh veth gets its carrier through the kernel's link watch, up to a second later; Fast
    # DDS reads the interfaces once, at start, and skips one that is not running yet.
    for spec in "$a $dev_a" "$b $dev_b"; do
      read -r ns dev <<< "$spec"
      for i in $(seq 100); do
        ip -n "$ns" -o link show dev "$dev" 2>/dev/null | grep -q 'state UP' && break
        [ "$i" = 100 ] && fail "$dev in $ns did not come up"
        sleep 0.05
      done
    done
    echo "$dev_a $dev_b"
    ;;
  down)
    down "$@"
    ;;
  reap)
    [ $# = 1 ] && [ -n "$1" ] || usage
    for ns in $(ip netns list 2>/dev/null | awk '{print $1}'); do
      case "$ns" in "$1"*) ;; *) continue ;; esac
      rest=${ns#"$1"}
      pid=${rest%%-*}
      case "$pid" in ''|*[!0-9]*) continue ;; esac
      alive "$pid" || down "$ns"
    done
    ;;
  *) usage ;;
esac
