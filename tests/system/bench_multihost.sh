#!/usr/bin/env bash
# Figures for docs/benchmarks.md, "Across network namespaces": the headline scenario
# (deploy/scenarios/indi_robust_nmpc_online_g4.yaml, lockstep) in REPEAT interleaved triples of
#   lo     deploy/launch.sh as it is (loopback and shared memory, one machine);
#   peers  two network namespaces joined by a veth pair (198.51.100.1 and .2), the NMPC worker in
#          the second, initial-peers profiles of deploy/qos/make-multihost.sh;
#   ds     the same namespaces, discovery through a Fast DDS Discovery Server in the first;
# each: the plant's run time from the start barrier to its last sample (summary.json
# distributed.run_wall_s), the start barrier's time (plant log) and the lockstep hop latencies.
# Root only; the namespaces are removed, with anything left in them, on exit.
#   tests/system/bench_multihost.sh BUILD_DIR [REPEAT=3]     # stdout: one JSON object
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
repeat=${2:-3}
[ "$(id -u)" = 0 ] || { echo "bench_multihost.sh: needs root (ip netns)" >&2; exit 2; }
scenario=$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml
out=$(mktemp -d /tmp/gg-bench-mh-XXXXXX)
a=gg-mh-$$-bench-a b=gg-mh-$$-bench-b va=ggv$$ba vb=ggv$$bb
addr_a=198.51.100.1 addr_b=198.51.100.2
remove_ns() {
  local ns=$1 sig pids
  for sig in TERM KILL; do
    pids=$(ip netns pids "$ns" 2>/dev/null || true)
    [ -z "$pids" ] && break
    kill -"$sig" $pids 2>/dev/null || true
    sleep 1
  done
  ip netns del "$ns" 2>/dev/null || true
}
trap 'remove_ns $b; remove_ns $a' EXIT
ip netns add "$a"
ip netns add "$b"
ip link add "$va" netns "$a" type veth peer name "$vb" netns "$b"
for x in "$a $va $addr_a" "$b $vb $addr_b"; do
  set -- $x
  ip -n "$1" link set lo up
  ip -n "$1" addr add "$3/24" dev "$2"
  ip -n "$1" link set "$2" up
done
# Fast DDS skips an interface that is not running yet when it starts.
for x in "$a $va" "$b $vb"; do
  set -- $x
  for _ in $(seq 1 100); do
    [ "$(ip netns exec "$1" cat "/sys/class/net/$2/operstate")" = up ] && break
    sleep 0.05
  done
done
mk=$root/deploy/qos/make-multihost.sh
"$mk" --self $addr_a --peer $addr_b > "$out/peers-a.xml"
"$mk" --self $addr_b --peer $addr_a > "$out/peers-b.xml"
"$mk" --self $addr_a --as-server > "$out/server.xml"
"$mk" --self $addr_a --server $addr_a:11811 > "$out/ds-a.xml"
"$mk" --self $addr_b --server $addr_a:11811 > "$out/ds-b.xml"
launch=("$root/deploy/launch.sh" --scenario "$scenario" --bin "$build/bin" --log-level info)
# The ds runs start two launch.sh, one per namespace, as on two hosts: they must share the run key
# (docs/security.md, "The run key"), or the worker proves no role to the others.
export GUSTGUARD_RUN_KEY=${GUSTGUARD_RUN_KEY:-$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')}

echo "bench: $out; load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for i in $(seq 1 "$repeat"); do
  "${launch[@]}" --out "$out/lo$i" 2>/dev/null
  FASTRTPS_DEFAULT_PROFILES_FILE=$out/peers-a.xml ip netns exec "$a" "${launch[@]}" \
    --out "$out/peers$i" --domain 1 --qos-of "nmpc=$out/peers-b.xml" --netns-of "nmpc=$b" 2>/dev/null
  ip netns exec "$a" fast-discovery-server -i 0 -l $addr_a -p 11811 -x "$out/server.xml" \
    > "$out/server$i.log" 2>&1 &
  server=$!
  FASTRTPS_DEFAULT_PROFILES_FILE=$out/ds-b.xml ip netns exec "$b" "${launch[@]}" \
    --out "$out/ds$i-b" --domain 1 --services nmpc 2>/dev/null &
  worker=$!
  FASTRTPS_DEFAULT_PROFILES_FILE=$out/ds-a.xml ip netns exec "$a" "${launch[@]}" \
    --out "$out/ds$i" --domain 1 --services logger,bound,indi,plant 2>/dev/null
  wait $worker
  kill -INT $server; wait $server
done
echo "bench: load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
python3 - "$out" "$repeat" <<'PY'
import json, re, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
def run(kind, i):
    d = f"{out}/{kind}{i}"
    s = json.load(open(f"{d}/summary.json"))
    m = re.search(r"start barrier passed after ([0-9.]+) s", open(f"{d}/logs/plant.log").read())
    return {"run_wall_s": s["distributed"]["run_wall_s"],
            "start_barrier_s": float(m.group(1)) if m else None,
            "state_to_plan_median_ms": s["latency_ms"]["state_to_plan"]["median"],
            "plan_to_command_median_ms": s["latency_ms"]["plan_to_command"]["median"],
            "state_to_command_median_ms": s["latency_ms"]["state_to_command"]["median"],
            "states": s["distributed"]["samples"]["state"]}
res = {}
for kind in ("lo", "peers", "ds"):
    runs = [run(kind, i) for i in range(1, n + 1)]
    res[kind] = {"runs": runs, "median": {k: statistics.median(r[k] for r in runs)
                                          for k in runs[0] if runs[0][k] is not None}}
print(json.dumps(res))
PY
