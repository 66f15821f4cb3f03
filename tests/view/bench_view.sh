#!/usr/bin/env bash
# tests/view/bench_view.sh BUILD [PAIRS=3] [SECONDS=20] [OUT_DIR]: what a viewer costs the
# control loop. Interleaved pairs of realtime runs of the headline scenario (launch.sh's default
# SCHED_FIFO and pinning; root), A without a bridge, B with `--view 0` and a Foxglove client
# (tests/view/ws_record.cjs) subscribed to every channel for the whole run. Prints per run and
# per side the indi hop (state -> command) median and p99, indi's plan deadline misses and what
# the client received, and the ratio B / A of the medians over the runs of each side
# (docs/benchmarks.md, "A viewer attached"). Needs the view's npm packages (deploy/view/setup.sh BUILD).
set -euo pipefail
build=$(cd "${1:?usage: bench_view.sh BUILD [PAIRS] [SECONDS] [OUT_DIR]}" && pwd)
pairs=${2:-3}
seconds=${3:-20}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${4:-$(mktemp -d /tmp/gg-bench-view-XXXXXX)}
mkdir -p "$out"
bash "$root/deploy/view/setup.sh" "$build" >/dev/null
export NODE_PATH=$build/view/node_modules
sed "s/^duration_s: .*/duration_s: $seconds.0/" "$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" > "$out/scenario.yaml"
client_pid=""
trap '[ -z "$client_pid" ] || kill "$client_pid" 2>/dev/null || true' EXIT
run_one() {  # run_one NAME view|none
  local dir=$out/$1
  rm -rf "$dir"
  if [ "$2" = view ]; then
    "$root/deploy/launch.sh" --scenario "$out/scenario.yaml" --out "$dir" --bin "$build/bin" \
      --clock realtime --view 0 > "$out/$1.log" 2>&1 &
    local launch=$! url="" i
    for i in $(seq 1 200); do
      url=$(grep -o 'ws://127.0.0.1:[0-9]*' "$dir/logs/bridge.log" 2>/dev/null | head -1 || true)
      [ -z "$url" ] || break
      sleep 0.05
    done
    [ -n "$url" ] || { echo "bench_view.sh: no bridge address in $dir/logs/bridge.log" >&2; exit 1; }
    node "$here/ws_record.cjs" "$url" "$dir.jsonl" $((seconds + 60)) > "$out/$1.client.log" 2>&1 &
    client_pid=$!
    wait $launch
    wait $client_pid || true
    client_pid=""
  else
    "$root/deploy/launch.sh" --scenario "$out/scenario.yaml" --out "$dir" --bin "$build/bin" \
      --clock realtime > "$out/$1.log" 2>&1
  fi
}
for i in $(seq 1 "$pairs"); do
  run_one "a$i" none
  run_one "b$i" view
done
python3 - "$out" "$pairs" <<'PY'
import json, statistics, sys
out, pairs = sys.argv[1], int(sys.argv[2])
rows = {"a": [], "b": []}
print(f"| run | indi hop median [ms] | indi hop p99 [ms] | plan deadline misses | messages to the client |")
print("|---|---|---|---|---|")
for i in range(1, pairs + 1):
    for side in "ab":
        s = json.load(open(f"{out}/{side}{i}/summary.json"))
        hop = s["latency_ms"]["state_to_command"]
        misses = s["distributed"]["services"]["indi"]["status"]["plan_deadline_misses"]
        got = "-"
        if side == "b":
            got = sum(1 for _ in open(f"{out}/b{i}.jsonl")) - 1
        rows[side].append((hop["median"], hop["p99"], misses))
        print(f"| {side}{i} ({'viewer' if side == 'b' else 'none'}) | {hop['median']:.3f} | {hop['p99']:.3f} | {misses} | {got} |")
def med(side, k):
    return statistics.median(r[k] for r in rows[side])
print()
print(f"median over runs: hop median {med('a',0):.3f} -> {med('b',0):.3f} ms ({med('b',0)/med('a',0):.2f} x), "
      f"hop p99 {med('a',1):.3f} -> {med('b',1):.3f} ms ({med('b',1)/med('a',1):.2f} x), "
      f"plan deadline misses {med('a',2)} -> {med('b',2)}")
PY
echo "bench_view.sh: runs in $out" >&2
