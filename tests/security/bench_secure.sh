#!/usr/bin/env bash
# Figures for docs/benchmarks.md, "DDS Security": the headline scenario in lockstep, plain
# against `launch.sh --secure`, ROUNDS interleaved rounds (the order rotates each round, so that
# neither variant always runs first), one run of each variant per round.
#   tests/security/bench_secure.sh BUILD_DIR [ROUNDS=11] [PROTECTIONS=default]
# PROTECTIONS: a comma-separated list of make-certs.sh --protection levels (default, minimal, none,
# full), each a variant of its own. Run time is the plant's, start barrier to last sample
# (summary.json distributed.run_wall_s; discovery and authentication excluded); the barrier time
# ("start barrier passed after", plant log) and launch.sh's whole wall time are reported beside it.
# Certificates are made once per level, before the runs. Eleven rounds by default: on a shared
# 2-core VM one round's ratio varies by more than +-0.1 (docs/benchmarks.md).
# stdout: one JSON object.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "bench_secure.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
rounds=${2:-11}
IFS=, read -r -a levels <<< "${3:-default}"
out=$(mktemp -d /tmp/gg-bench-secure-XXXXXX)
scenario=$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml
variants=(plain)
for l in "${levels[@]}"; do
  "$root/deploy/security/make-certs.sh" --protection "$l" "$out/certs-$l" 2>/dev/null
  variants+=("secure-$l")
done
echo "bench: $out; load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
n=${#variants[@]}
for r in $(seq 1 "$rounds"); do
  for k in $(seq 0 $((n - 1))); do
    v=${variants[$(( (k + r) % n ))]}
    args=()
    [ "$v" != plain ] && args=(--certs "$out/certs-${v#secure-}")
    mkdir -p "$out/$v-$r"
    "$root/deploy/launch.sh" --scenario "$scenario" --out "$out/$v-$r" --bin "$build/bin" \
      --log-level info "${args[@]}" 2> "$out/$v-$r/launch.err" ||
      echo "bench: $v round $r: launch.sh failed (see $out/$v-$r/launch.err)" >&2
  done
done
echo "bench: load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
python3 - "$out" "$rounds" "${variants[@]}" <<'PY'
import json, re, statistics, sys
out, rounds, variants = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def one(v, r):
    d = f"{out}/{v}-{r}"
    try:
        s = json.load(open(f"{d}/summary.json"))["distributed"]
        m = json.load(open(f"{d}/manifest.json"))["launcher"]
    except (OSError, KeyError, ValueError):
        return None
    barrier = None
    for line in open(f"{d}/logs/plant.log"):
        g = re.search(r"start barrier passed after ([0-9.]+) s", line)
        if g:
            barrier = float(g.group(1))
    return {"run_wall_s": s["run_wall_s"], "states": s["samples"]["state"],
            "barrier_s": barrier, "launch_wall_s": m["wall_time_s"]}
res = {v: [one(v, r) for r in range(1, rounds + 1)] for v in variants}
def stats(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return {"n": 0, "median": None, "p99": None, "min": None, "max": None}
    # p99 by nearest rank: with fewer than 100 runs it is the slowest one.
    p99 = xs[min(len(xs) - 1, max(0, -(-99 * len(xs) // 100) - 1))]
    return {"n": len(xs), "median": statistics.median(xs), "p99": p99, "min": xs[0], "max": xs[-1]}
report = {"rounds": rounds, "runs": res, "variants": {}}
for v in variants:
    rows = [x for x in res[v] if x]
    report["variants"][v] = {k: stats([x[k] for x in rows]) for k in ("run_wall_s", "barrier_s", "launch_wall_s")}
    if v != "plain":
        ratio = [s["run_wall_s"] / p["run_wall_s"] for s, p in zip(res[v], res["plain"]) if s and p]
        report["variants"][v]["ratio_to_plain_same_round"] = {"values": ratio, **stats(ratio)}
print(json.dumps(report, indent=1))
PY
