#!/usr/bin/env bash
# Figures for docs/benchmarks.md, "Distributed run":
#  1. lockstep distributed vs in-process wall time, the headline scenario (G = 4, 5 s), REPEAT
#     interleaved pairs; distributed time is the plant's, start barrier to last sample
#     (discovery excluded: summary.json distributed.run_wall_s), in-process the runner's
#     (manifest.json wall_time_s);
#  2. a realtime run of REALTIME_S seconds: indi hop (state -> command) median/p99, plan deadline
#     misses (requested by indi), fallback ticks, stale-command samples at the plant.
#     KEEP_AWAKE=1: the realtime run with launch.sh --keep-awake (a busy loop per CPU).
#   tests/system/bench_distributed.sh BUILD_DIR [REPEAT=3] [REALTIME_S=60] [KEEP_AWAKE=0]
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "bench_distributed.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
repeat=${2:-3}
rt_s=${3:-60}
keep_awake=${4:-0}
rt_flags=()
[ "$keep_awake" = 1 ] && rt_flags+=(--keep-awake)
out=$(mktemp -d /tmp/gg-bench-dds-XXXXXX)
scenario=$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml
echo "bench: $out; load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for i in $(seq 1 "$repeat"); do
  "$build/bin/gustguard-sim" --scenario "$scenario" --out "$out/sim$i" --log-level warn
  "$root/deploy/launch.sh" --scenario "$scenario" --out "$out/dds$i" --bin "$build/bin" --log-level warn 2>/dev/null
done
sed "s/^duration_s:.*/duration_s: $rt_s/" "$scenario" > "$out/realtime.yaml"
"$root/deploy/launch.sh" --clock realtime "${rt_flags[@]}" --scenario "$out/realtime.yaml" --out "$out/rt" --bin "$build/bin" --log-level warn 2>/dev/null
python3 - "$out" "$repeat" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
sim = [json.load(open(f"{out}/sim{i}/manifest.json"))["wall_time_s"] for i in range(1, n + 1)]
dds = [json.load(open(f"{out}/dds{i}/summary.json"))["distributed"]["run_wall_s"] for i in range(1, n + 1)]
ratio = [d / s for d, s in zip(dds, sim)]
rt = json.load(open(f"{out}/rt/summary.json"))
svc = rt["distributed"]["services"]
print(json.dumps({
    "lockstep": {"inprocess_wall_s": sim, "distributed_wall_s": dds, "ratio": ratio,
                 "ratio_median": statistics.median(ratio),
                 "distributed_samples": json.load(open(f"{out}/dds1/summary.json"))["distributed"]["samples"]},
    "realtime": {"duration_s": rt["duration_s"],
                 "keep_awake_loops": json.load(open(f"{out}/rt/manifest.json"))["launcher"].get("keep_awake_loops", 0), "lco_pitch_amplitude_deg": rt["lco_pitch_amplitude_deg"],
                 "latency_ms": rt["latency_ms"],
                 "indi_plan_deadline_misses": svc["indi"]["status"]["plan_deadline_misses"],
                 "indi_state_plus_plan_deadline_misses": svc["indi"]["deadline_misses"],
                 "indi_fallback_ticks": svc["indi"]["status"]["fallback_ticks"],
                 "indi_shifted_plan_ticks": svc["indi"]["status"]["shifted_plan_ticks"],
                 "nmpc_offered_deadline_misses": svc["nmpc"]["deadline_misses"],
                 "nmpc_skipped_ticks": svc["nmpc"]["status"]["skipped_ticks"],
                 "nmpc": rt.get("nmpc"),
                 "plant_overruns": svc["plant"]["status"]["overruns"],
                 "plant_command_held": svc["plant"]["status"]["command_held"],
                 "plant_command_zeroed": svc["plant"]["status"]["command_zeroed"],
                 "states_logged": rt["distributed"]["samples"]["state"]}}))
PY
echo "bench: load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
