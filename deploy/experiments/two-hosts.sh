#!/usr/bin/env bash
# A run across two "hosts" on one machine, done the way docs/architecture.md ("Several hosts")
# tells a user to do it on two machines: two network namespaces joined by a veth with a one-way
# delay (gustguard-linkem), each host with its own install prefix unpacked from the package
# (dpkg-deb -x), its own bundle of keys only, its own launch.sh, and a mount namespace in which
# the source tree and the other host's files are an empty directory. A (198.51.100.1) runs plant,
# indi, bound and logger and the Discovery Server (initial peers with --secure); B (198.51.100.2)
# the worker, restarted by its own launcher. The run file goes from A to B by a copy (on real hosts: scp). Needs root.
#
#   deploy/experiments/two-hosts.sh --out DIR [--deb FILE] [--scenario FILE|NAME]
#       [--duration-s S] [--clock lockstep|realtime] [--realtime S] [--secure] [--keep-awake]
#       [--delay-ms D] [--kill-worker-at S] [--clock-offset-ms E] [--hide DIR]... [--compare]
#       [--domain N]
#
# --deb: the package (default: the newest build/package/gustguard_*.deb beside this checkout,
# deploy/package.sh makes it); --scenario: a file (copied to both hosts) or the name of an
# installed one (default indi_robust_nmpc_online_g4.yaml); --duration-s S: its duration set to S;
# --realtime S: --clock realtime --duration-s S; --delay-ms: one-way delay on the link (default
# 2); --kill-worker-at S: SIGKILL B's worker S seconds after the plant's start barrier (B's
# launcher restarts it after 0.5 s); --clock-offset-ms E: B's services' clock E ms ahead of A's
# (GUSTGUARD_CLOCK_OFFSET_MS, docs/architecture.md "Several hosts", "Clocks"); --hide DIR: also
# hidden from both hosts (the checkout this script is in, and its build/, are hidden always);
# --compare: A's installed gustguard-sim runs the scenario in-process and the trajectories are
# compared cell for cell as written, all but solve_ms (lockstep; exit 1 when they differ);
# --domain: the run's DDS domain (default: A's launcher picks a free one).
# DIR: host-a/ and host-b/ (each: root/ the unpacked package, certs/ its bundle, run/ its run
# directory, launch.log), ca/ (the CAs; on neither host), run.env, link.log, two-hosts.json
# (what was run, the exit codes, when the worker was killed).
# Exit codes: 0 both launchers 0 (3 from either, with --kill-worker-at: the death they record);
# 1 a launcher failed, or --compare found a difference; 2 bad arguments; 3 no namespaces here.
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
here=$(cd "$(dirname "$0")" && pwd)
die() { echo "two-hosts.sh: $*" >&2; exit 2; }
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; }
cmdline="$0 $*"
out="" deb="" scenario=indi_robust_nmpc_online_g4.yaml duration="" clock=lockstep secure=0
keep_awake=0 delay=2 kill_at="" offset="" compare=0 domain=""
hide=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out|--deb|--scenario|--duration-s|--clock|--realtime|--delay-ms|--kill-worker-at|--clock-offset-ms|--hide|--domain)
      [ $# -ge 2 ] || die "$1 needs a value (--help)" ;;
  esac
  case "$1" in
    --out) out=$2; shift 2 ;;
    --deb) deb=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --duration-s) duration=$2; shift 2 ;;
    --clock) clock=$2; shift 2 ;;
    --realtime) clock=realtime; duration=$2; shift 2 ;;
    --secure) secure=1; shift ;;
    --keep-awake) keep_awake=1; shift ;;
    --delay-ms) delay=$2; shift 2 ;;
    --kill-worker-at) kill_at=$2; shift 2 ;;
    --clock-offset-ms) offset=$2; shift 2 ;;
    --hide) hide+=("$(cd "$2" && pwd)"); shift 2 ;;
    --compare) compare=1; shift ;;
    --domain) domain=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown argument '$1' (--help)" ;;
  esac
done
number() { [[ $2 =~ ^-?[0-9]+(\.[0-9]+)?$ ]] || die "$1 takes a number, not '$2'"; }
[ -n "$out" ] || die "--out DIR is required (--help)"
case "$clock" in lockstep|realtime) ;; *) die "--clock takes lockstep or realtime, not '$clock'" ;; esac
[ -z "$duration" ] || number --duration-s "$duration"
number --delay-ms "$delay"
[ -z "$kill_at" ] || number --kill-worker-at "$kill_at"
[ -z "$offset" ] || number --clock-offset-ms "$offset"
[ $keep_awake = 0 ] || [ $clock = realtime ] || die "--keep-awake is for a realtime run"
[ $compare = 0 ] || [ $clock = lockstep ] || die "--compare is for a lockstep run (realtime runs differ)"
[ "$(id -u)" = 0 ] || { echo "two-hosts.sh: needs root (ip netns, unshare -m, mount)" >&2; exit 3; }
for tool in ip unshare dpkg-deb mount; do
  command -v $tool > /dev/null || { echo "two-hosts.sh: $tool is missing" >&2; exit 3; }
done
# The checkout this script is in (if it is in one) and its build tree are hidden from both hosts.
checkout=$(cd "$here/../.." && pwd)
if [ -d "$checkout/deploy" ] && [ -f "$checkout/CMakeLists.txt" ]; then
  hide+=("$checkout")
  if [ -z "$deb" ]; then deb=$(ls -t "$checkout"/build/package/gustguard_*.deb 2>/dev/null | head -1 || true); fi
fi
[ -n "$deb" ] || die "--deb FILE is required here (deploy/package.sh makes one)"
[ -f "$deb" ] || die "--deb $deb: no such file"
deb=$(cd "$(dirname "$deb")" && pwd)/$(basename "$deb")
mkdir -p "$out"
out=$(cd "$out" && pwd)
for h in "${hide[@]}"; do
  case "$out/" in "$h"/*) die "--out $out is inside $h, which the hosts cannot see" ;; esac
done

# Each host's prefix: the package unpacked (what apt-get install puts in /usr).
for h in a b; do
  rm -rf "$out/host-$h"
  mkdir -p "$out/host-$h/root"
  dpkg-deb -x "$deb" "$out/host-$h/root"
done
G_a=$out/host-a/root/usr/share/gustguard G_b=$out/host-b/root/usr/share/gustguard
[ -x "$G_a/launch.sh" ] || die "$deb holds no usr/share/gustguard/launch.sh"
# The scenario, on both hosts: an installed one by name, or a file copied beside each.
if [ -f "$scenario" ]; then src_scenario=$scenario; else src_scenario=$G_a/scenarios/$scenario; fi
[ -f "$src_scenario" ] || die "--scenario $scenario: neither a file nor installed ($G_a/scenarios)"
name=$(basename "$src_scenario")
for h in a b; do
  if [ -n "$duration" ]; then
    { grep -v '^duration_s:' "$src_scenario"; echo "duration_s: $duration"; } > "$out/host-$h/$name"
  else
    cp "$src_scenario" "$out/host-$h/$name"
  fi
done
# The keys: made once (the CAs stay in ca/, on neither host), each host given its bundle only.
if [ $secure = 1 ]; then
  rm -rf "$out/ca"
  "$G_a/security/make-certs.sh" --out "$out/ca" --host a=plant,indi,bound,logger --host b=nmpc \
    > "$out/make-certs.log" 2>&1 || { cat "$out/make-certs.log" >&2; exit 1; }
  cp -a "$out/ca/hosts/a" "$out/host-a/certs"
  cp -a "$out/ca/hosts/b" "$out/host-b/certs"
fi

pair=$G_a/netem/netns-pair.sh
prefix=gg-2h-
"$pair" reap $prefix
ns_a=$prefix$$-a ns_b=$prefix$$-b
addr_a=198.51.100.1 addr_b=198.51.100.2
em_pid="" pid_a="" pid_b=""
cleanup() {
  local code=$?
  for p in $pid_b $pid_a $em_pid; do kill -TERM "$p" 2>/dev/null || true; done
  for p in $pid_b $pid_a $em_pid; do wait "$p" 2>/dev/null || true; done
  "$pair" down "$ns_b" "$ns_a" > /dev/null 2>&1 || true
  if [ $code != 0 ] && [ -n "${failed:-}" ]; then echo "two-hosts.sh: failed: $failed" >&2; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
read -r dev_a _ < <("$pair" up "$ns_a" "$ns_b") || true
[ -n "${dev_a:-}" ] || { echo "two-hosts.sh: could not make the namespaces" >&2; exit 3; }
rm -f "$out/link.ready"
"$out/host-a/root/usr/bin/gustguard-linkem" --netns "$ns_a" --dev "$dev_a" --delay-ms "$delay" \
  --rt-priority 90 --ready-file "$out/link.ready" > "$out/link.log" 2>&1 &
em_pid=$!
for _ in $(seq 200); do [ -e "$out/link.ready" ] && break; kill -0 $em_pid 2>/dev/null || break; sleep 0.05; done
[ -e "$out/link.ready" ] || { echo "two-hosts.sh: the link emulator did not start:" >&2; cat "$out/link.log" >&2; exit 1; }

q() { printf '%q' "$1"; }
# host H ARGS...: H's launch.sh in H's network namespace, in a mount namespace of its own where
# the hidden directories, the CAs and the other host's directory are empty; a clean environment.
host() {
  local h=$1 other ns hs="" d
  shift
  if [ "$h" = a ]; then other=b ns=$ns_a; else other=a ns=$ns_b; fi
  mkdir -p "$out/empty"
  for d in "${hide[@]}" "$out/host-$other" "$out/ca"; do
    [ -e "$d" ] || continue
    hs+="mount --bind $(q "$out/empty") $(q "$d"); "
  done
  local -a env=(PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root)
  if [ "$h" = b ] && [ -n "$offset" ]; then env+=(GUSTGUARD_CLOCK_OFFSET_MS="$offset"); fi
  local cmd="" a
  for a in "$@"; do cmd+=" $(q "$a")"; done
  ip netns exec "$ns" unshare --mount --propagation private bash -c \
    "set -e; $hs cd /; for d in ${hide[*]@Q}; do [ -z \"\$(ls -A \"\$d\")\" ] || { echo \"two-hosts.sh: \$d is still visible\" >&2; exit 90; }; done; exec env -i ${env[*]@Q}$cmd" \
    > "$out/host-$h/launch.log" 2>&1
}
common=(--clock "$clock" --log-level info)
[ $keep_awake = 0 ] || common+=(--keep-awake)
[ -z "$domain" ] || common+=(--domain "$domain")
args_a=("$G_a/launch.sh" --scenario "$out/host-a/$name" --out "$out/host-a/run" "${common[@]}"
        --services logger,bound,indi,plant --address $addr_a --write-run-file "$out/host-a/run.env")
# Discovery: A's launcher starts a Discovery Server; a secure run goes by initial peers (secure
# participants do not match through the server: docs/architecture.md, "Several hosts").
if [ $secure = 1 ]; then args_a+=(--peer $addr_b); else args_a+=(--start-discovery-server); fi
args_b=("$G_b/launch.sh" --run-file "$out/host-b/run.env" --scenario "$out/host-b/$name"
        --out "$out/host-b/run" --only nmpc --address $addr_b --restart nmpc --log-level info)
[ $keep_awake = 0 ] || args_b+=(--keep-awake)
if [ $secure = 1 ]; then
  args_a+=(--certs "$out/host-a/certs"); args_b+=(--certs "$out/host-b/certs")
fi
rm -f "$out/host-a/run.env" "$out/host-b/run.env"
started=$(date -u +%FT%TZ) load_before=$(cut -d' ' -f1-3 /proc/loadavg)
host a "${args_a[@]}" &
pid_a=$!
for _ in $(seq 600); do [ -s "$out/host-a/run.env" ] && break; kill -0 $pid_a 2>/dev/null || break; sleep 0.05; done
[ -s "$out/host-a/run.env" ] || { wait $pid_a || true; pid_a=""; echo "two-hosts.sh: host A wrote no run file:" >&2; tail -20 "$out/host-a/launch.log" >&2; exit 1; }
cp "$out/host-a/run.env" "$out/host-b/run.env"  # on two machines: scp, never over DDS
host b "${args_b[@]}" &
pid_b=$!

killed_at="" killed_pid=""
if [ -n "$kill_at" ]; then
  plant_log=$out/host-a/run/logs/plant.log
  for _ in $(seq 1200); do
    grep -q 'start barrier passed' "$plant_log" 2>/dev/null && break
    kill -0 $pid_a 2>/dev/null || break; sleep 0.02
  done
  if grep -q 'start barrier passed' "$plant_log" 2>/dev/null; then
    sleep "$kill_at"
    killed_pid=$(awk '$1 == "nmpc" { p = $2 } END { print p }' "$out/host-b/run/services.txt")
    if [ -n "$killed_pid" ] && kill -KILL "$killed_pid" 2>/dev/null; then
      killed_at=$(date -u +%FT%T.%3NZ)
      echo "two-hosts.sh: killed B's worker (pid $killed_pid) $kill_at s after the start barrier" >&2
    fi
  fi
fi
rc_a=0 rc_b=0
wait $pid_a || rc_a=$?; pid_a=""
# B's launcher ends with its worker, at the end of the run; a run A gave up leaves it waiting.
for _ in $(seq 300); do kill -0 $pid_b 2>/dev/null || break; sleep 0.1; done
if kill -0 $pid_b 2>/dev/null; then
  echo "two-hosts.sh: B's launcher still runs 30 s after A's ended: stopped" >&2
  kill -TERM $pid_b 2>/dev/null || true
fi
wait $pid_b || rc_b=$?; pid_b=""
kill -TERM $em_pid 2>/dev/null || true; wait $em_pid 2>/dev/null || true; em_pid=""

same=""
if [ $compare = 1 ] && [ $rc_a = 0 ]; then
  host a "$out/host-a/root/usr/bin/gustguard-sim" --scenario "$out/host-a/$name" --out "$out/host-a/sim" ||
    { echo "two-hosts.sh: A's gustguard-sim failed:" >&2; tail -20 "$out/host-a/launch.log" >&2; exit 1; }
  # Every cell but solve_ms (a wall time) equal as written, to the last digit.
  same=$(python3 - "$out/host-a/sim/trajectory.csv" "$out/host-a/run/trajectory.csv" <<'EOF'
import csv, sys
a, b = (list(csv.reader(open(f))) for f in sys.argv[1:3])
skip = a[0].index("solve_ms") if a and "solve_ms" in a[0] else -1
ok = len(a) == len(b) > 1 and a[0] == b[0] and all(
    len(x) == len(y) and all(i == skip or u == v for i, (u, v) in enumerate(zip(x, y)))
    for x, y in zip(a, b))
print("true" if ok else "false")
EOF
)
fi
python3 - "$out/two-hosts.json" "$cmdline" "$deb" "$clock" "$delay" "$secure" "$rc_a" "$rc_b" \
  "$started" "$load_before" "$(nproc)" "$kill_at" "$killed_at" "$offset" "$same" \
  "$out/host-b/run/logs/nmpc.log" <<'EOF'
import json, re, sys
(f, cmd, deb, clock, delay, secure, rc_a, rc_b, started, load, cpus, kill_at, killed_at, offset,
 same, worker_log) = sys.argv[1:]
# The worker's measure of its clock against A's (realtime), its last one in its log.
measured = None
try:
    for m in re.finditer(r"clock offset to the plant's host \(ours minus its\), ([^:]*): "
                         r"(-?[0-9.]+) ms \+- ([0-9.]+) ms \(([0-9]+) exchanges\)",
                         open(worker_log).read()):
        measured = {"when": m[1], "offset_ms": float(m[2]), "uncertainty_ms": float(m[3]),
                    "exchanges": int(m[4])}
except OSError:
    pass
json.dump({"arguments": cmd, "package": deb, "clock": clock, "one_way_delay_ms": float(delay),
           "secure": secure == "1", "exit_a": int(rc_a), "exit_b": int(rc_b),
           "started_utc": started, "loadavg_before": load, "cpus": int(cpus),
           "kill_worker_at_s": float(kill_at) if kill_at else None,
           "worker_killed_utc": killed_at or None,
           "clock_offset_ms": float(offset) if offset else 0.0,
           "worker_measured_clock_offset": measured,
           "trajectory_equals_in_process": None if same == "" else same == "true"},
          open(f, "w"), indent=2)
EOF
echo "two-hosts.sh: A exit $rc_a ($out/host-a/run), B exit $rc_b ($out/host-b/run)${same:+, trajectory equals in-process: $same}" >&2
ok() { [ "$1" = 0 ] || { [ -n "$killed_at" ] && [ "$1" = 3 ]; }; }
ok $rc_a && ok $rc_b || exit 1
[ "$same" != false ] || exit 1
exit 0
