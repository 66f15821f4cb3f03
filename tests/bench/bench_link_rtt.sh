#!/usr/bin/env bash
# The delay gustguard-linkem adds, seen by DDS: round trips (a State out, a Plan back, the worker's
# hop) between two network namespaces with the emulator on the veth, one run per one-way delay.
# Root and `ip netns` needed.
#
#   tests/bench/bench_link_rtt.sh [BUILD_DIR] [--delays-ms 0,1,2,5,10,20] [--count 500]
#                                 [--period-ms 10] [--jitter-ms 0] [--out FILE.json]
#
# gustguard-probe-rtt answers in namespace b; first without the emulator (row "none": the bare
# veth), then for each delay d with the emulator on a's end of the veth (both directions,
# SCHED_FIFO 90): the pinger in a sends --count pings (after 50 not counted) and the emulator
# stops. Prints a table: RTT median and p99, the median RTT added against the same run's d = 0
# ("added"), what the emulator was asked to add (2 d), their ratio, and the emulator's own
# lateness (how long after its due time it let a packet go, p99). The
# load average before and after is printed: figures taken while the machine was busy are not
# benchmark figures. The namespaces and the emulator go on exit, however it ends.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$root/build
delays=0,1,2,5,10,20 count=500 period=10 jitter=0 out=""
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
while [ $# -gt 0 ]; do
  case "$1" in
    --delays-ms) delays=$2; shift 2 ;;
    --count) count=$2; shift 2 ;;
    --period-ms) period=$2; shift 2 ;;
    --jitter-ms) jitter=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_link_rtt.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
bin=$build/bin
for exe in gustguard-linkem gustguard-probe-rtt; do
  [ -x "$bin/$exe" ] || { echo "bench_link_rtt.sh: no $bin/$exe (build first)" >&2; exit 2; }
done
[ "$(id -u)" = 0 ] || { echo "bench_link_rtt.sh: needs root (network namespaces)" >&2; exit 2; }

pair=$root/deploy/netem/netns-pair.sh
prefix=gg-rtt-
"$pair" reap $prefix
ns_a=$prefix$$-a ns_b=$prefix$$-b
work=$(mktemp -d)
pong_pid="" em_pid=""
cleanup() {
  local code=$?
  if [ -n "$em_pid" ]; then kill -TERM "$em_pid" 2>/dev/null || true; wait "$em_pid" 2>/dev/null || true; fi
  if [ -n "$pong_pid" ]; then kill -TERM "$pong_pid" 2>/dev/null || true; wait "$pong_pid" 2>/dev/null || true; fi
  "$pair" down "$ns_b" "$ns_a" || true
  rm -rf "$work"
  if [ $code != 0 ] && [ -n "${failed:-}" ]; then echo "bench_link_rtt.sh: failed: $failed" >&2; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
read -r dev_a dev_b < <("$pair" up "$ns_a" "$ns_b") || exit 1
[ -n "${dev_a:-}" ] || exit 1
"$root/deploy/qos/make-multihost.sh" --self 198.51.100.1 --peer 198.51.100.2 > "$work/a.xml" || exit 1
"$root/deploy/qos/make-multihost.sh" --self 198.51.100.2 --peer 198.51.100.1 > "$work/b.xml" || exit 1
domain=0  # the namespaces' ports are their own: no other run can be on this domain

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) CPUs; $(date -u +%FT%TZ)"
ip netns exec "$ns_b" env FASTRTPS_DEFAULT_PROFILES_FILE="$work/b.xml" \
  "$bin/gustguard-probe-rtt" --role pong --domain $domain > "$work/pong.log" 2>&1 &
pong_pid=$!

ping() {  # ping LABEL JSON LOG
  ip netns exec "$ns_a" env FASTRTPS_DEFAULT_PROFILES_FILE="$work/a.xml" \
    "$bin/gustguard-probe-rtt" --role ping --domain $domain --count "$count" --period-ms "$period" \
    --label "$1" --json "$2" > "$3" 2>&1 ||
    { echo "bench_link_rtt.sh: ping ($1) failed:" >&2; cat "$3" >&2; exit 1; }
}
ping "no emulator" "$work/ping-none.json" "$work/ping-none.log"
results=()
IFS=, read -r -a dlist <<< "$delays"
for d in "${dlist[@]}"; do
  rm -f "$work/ready"
  "$bin/gustguard-linkem" --netns "$ns_a" --dev "$dev_a" --delay-ms "$d" --jitter-ms "$jitter" \
    --rt-priority 90 --stats "$work/linkem-$d.json" --ready-file "$work/ready" \
    > "$work/linkem-$d.log" 2>&1 &
  em_pid=$!
  for _ in $(seq 200); do [ -e "$work/ready" ] && break; kill -0 $em_pid 2>/dev/null || break; sleep 0.05; done
  [ -e "$work/ready" ] || { echo "bench_link_rtt.sh: emulator did not start:" >&2; cat "$work/linkem-$d.log" >&2; exit 1; }
  ping "delay $d ms" "$work/ping-$d.json" "$work/ping-$d.log"
  kill -TERM $em_pid 2>/dev/null || true; wait $em_pid || true; em_pid=""
  results+=("$d")
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$work" "$jitter" "$out" "${results[@]}" <<'EOF'
import json, sys
work, jitter, out, delays = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4:]
rows = []
p = json.load(open(f"{work}/ping-none.json"))
none = {"delay_ms": None, "count": p["count"], "lost": p["lost"], "rtt_median_ms": p["rtt_ms"]["median"],
        "rtt_p99_ms": p["rtt_ms"]["p99"], "rtt_max_ms": p["rtt_ms"]["max"]}
for d in delays:
    p = json.load(open(f"{work}/ping-{d}.json"))
    s = json.load(open(f"{work}/linkem-{d}.json"))
    rows.append({"delay_ms": float(d), "jitter_ms": jitter, "count": p["count"], "lost": p["lost"],
                 "rtt_median_ms": p["rtt_ms"]["median"], "rtt_p99_ms": p["rtt_ms"]["p99"],
                 "rtt_max_ms": p["rtt_ms"]["max"],
                 "emulator_late_p99_ms": max(s["a_to_b"]["late_ms"]["p99"], s["b_to_a"]["late_ms"]["p99"]),
                 "packets": s["a_to_b"]["packets"] + s["b_to_a"]["packets"]})
base = next((r for r in rows if r["delay_ms"] == 0), None)
print("| one-way delay (ms) | RTT median (ms) | RTT p99 (ms) | added, median (ms) | asked 2d (ms) | ratio | emulator late p99 (ms) | lost |")
print("|---|---|---|---|---|---|---|---|")
print(f"| none (no emulator) | {none['rtt_median_ms']:.3f} | {none['rtt_p99_ms']:.3f} | - | - | - | - | "
      f"{none['lost']} of {none['count']} |")
for r in rows:
    added = r["rtt_median_ms"] - base["rtt_median_ms"] if base else float("nan")
    r["added_median_ms"] = added
    asked = 2 * r["delay_ms"]
    ratio = f"{added / asked:.3f}" if asked > 0 else "-"
    print(f"| {r['delay_ms']:g} | {r['rtt_median_ms']:.3f} | {r['rtt_p99_ms']:.3f} | {added:.3f} | "
          f"{asked:g} | {ratio} | {r['emulator_late_p99_ms']:.3f} | {r['lost']} of {r['count']} |")
if out:
    json.dump({"no_emulator": none, "delays": rows}, open(out, "w"), indent=2)
EOF
