#!/usr/bin/env bash
# One CTest case of the load tier (label `load`; docs/benchmarks.md, "Under load"): the realtime
# headline run (5 s) under one load, checked against the record's targets.
#
#   tests/load/load_case.sh CASE OUT_DIR BIN_DIR
#
# CASE: hogs (two busy loops at normal priority beside the run), commands (gustguard-rogue
# without the run key writing Commands at 100 kHz, in the run's partition, read off discovery),
# states (the same with States), flood (Commands at 100 kHz and States at 10 kHz), both (hogs and
# flood at once), stranger (Commands and States at 100 kHz each from rogues that stay out of the
# run's partition, as another program on the domain would), hogs-stranger (hogs and stranger), memory (stress-ng filling half the
# memory and paging it, 2 workers), slowdisk (every service's writes to files delayed as by a
# slow disk: tests/load/slow_disk.c, LD_PRELOAD). Fails unless launch.sh exits 0,
# trajectory.csv has every row (5,001), summary.json misses no truth row and no state seq, indi
# counts no plan deadline miss beyond LOAD_MAX_PLAN_MISSES (default 0), and, for a flood, the
# services rejected the rogue's samples (counted in their `rejected`), or, for the stranger, no
# reader of the run matched its writers and none of its samples reached a service.
set -euo pipefail
case_=$1 out=$2 bin=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
max_plan_misses=${LOAD_MAX_PLAN_MISSES:-0}
rm -rf -- "$out"
mkdir -p "$out"
export FASTRTPS_DEFAULT_PROFILES_FILE=$root/deploy/qos/loopback.xml
pids=()
cleanup() { if [ ${#pids[@]} -gt 0 ]; then kill "${pids[@]}" 2>/dev/null || true; wait "${pids[@]}" 2>/dev/null || true; fi; }
trap cleanup EXIT
# A domain of this test (170..179, below launch.sh's own range), one no participant uses.
domain=""
for d in $(seq 170 179); do
  base=$((7400 + 250 * d))
  if ! ss -Huan | awk -v b=$base '{ n = split($4, a, ":"); p = a[n] + 0; if (p >= b && p < b + 250) f = 1 } END { exit !f }'; then
    domain=$d; break
  fi
done
[ -n "$domain" ] || { echo "load_case.sh: no free domain in 170..179" >&2; exit 1; }
case "$case_" in
  hogs|both|hogs-stranger) for _ in 1 2; do bash -c 'while :; do :; done' & pids+=($!); done ;;
  commands|states|flood|stranger) ;;
  memory)
    command -v stress-ng > /dev/null || { echo "load_case.sh: memory needs stress-ng (deploy/install-deps.sh)" >&2; exit 2; }
    stress-ng --vm 2 --vm-bytes 50% --vm-keep --page-in --timeout 120s --quiet > "$out/stress-ng.log" 2>&1 &
    pids+=($!)
    sleep 3 ;;  # the workers' memory filled before the run starts
  slowdisk)
    shim=${LOAD_SLOW_DISK_SO:-$bin/../lib/gustguard-slow-disk.so}
    [ -r "$shim" ] || shim=$(dirname "$bin")/tests/load/gustguard-slow-disk.so
    [ -r "$shim" ] || { echo "load_case.sh: slowdisk needs the shim (target gustguard-slow-disk)" >&2; exit 2; }
    export LD_PRELOAD=$shim GG_SLOW_DISK_WRITE_MS=${GG_SLOW_DISK_WRITE_MS:-2} \
      GG_SLOW_DISK_SYNC_MS=${GG_SLOW_DISK_SYNC_MS:-50} GG_SLOW_DISK_MBPS=${GG_SLOW_DISK_MBPS:-5} ;;
  *) echo "load_case.sh: no case $case_ (hogs, commands, states, flood, both, stranger, hogs-stranger, memory, slowdisk)" >&2; exit 2 ;;
esac
rc=0
"$root/deploy/launch.sh" --scenario "$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" \
  --clock realtime --out "$out/run" --domain "$domain" --bin "$bin" > "$out/launch.log" 2>&1 &
launcher=$!
floods="" stranger=()
case "$case_" in
  commands) floods=command:100000 ;;
  states) floods=state:100000 ;;
  flood|both) floods="command:100000 state:10000" ;;
  stranger|hogs-stranger) floods="command:100000 state:100000" stranger=(--stranger) ;;
esac
if [ -n "$floods" ]; then
  for _ in $(seq 1 300); do [ -e "$out/run/logs/plant.log" ] && break; sleep 0.1; done
  for a in $floods; do
    env -u GUSTGUARD_RUN_KEY -u LD_PRELOAD "$bin/gustguard-rogue" --domain "$domain" \
      --attack "${a%%:*}" --rate "${a#*:}" "${stranger[@]}" --arm-after 8 --duration 40 \
      --until-end --report "$out/rogue-${a%%:*}.json" --log-level warn \
      > "$out/rogue-${a%%:*}.log" 2>&1 &
    pids+=($!)
  done
fi
wait "$launcher" || rc=$?
cleanup
pids=()
tail -3 "$out/launch.log"
python3 - "$out" "$case_" "$rc" "$max_plan_misses" "$floods" <<'PY'
import json, os, sys
out, case, rc, max_plan = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
floods = [f.split(":")[0] for f in sys.argv[5].split()]
run = os.path.join(out, "run")
s = json.load(open(os.path.join(run, "summary.json")))
d = s["distributed"]
rows = sum(1 for _ in open(os.path.join(run, "trajectory.csv"))) - 1
bad = []
indi = d["services"].get("indi", {}).get("status")
if indi is None:
    bad.append("no status of indi reached the logger")
    indi = {"plan_deadline_misses": float("nan"), "deadline_misses": float("nan")}
figures = {"exit": rc, "rows": rows, "missing": d["missing"], "delivered": d.get("delivered"),
           "plan_deadline_misses": indi["plan_deadline_misses"],
           "indi_deadline_misses": indi["deadline_misses"],
           "hop_p99_ms": s["latency_ms"]["state_to_command"]["p99"],
           "lco_deg": s.get("lco_pitch_amplitude_deg"),
           "rejected": {k: v.get("rejected") for k, v in d["services"].items()}}
print(json.dumps(figures, indent=1))
if rc != 0: bad.append("launch.sh exited %d, expected 0" % rc)
if rows != 5001: bad.append("trajectory.csv has %d rows, expected 5001" % rows)
if d["missing"]["truth_rows"] or d["missing"]["state_seqs"]:
    bad.append("missing %s" % d["missing"])
if not indi["plan_deadline_misses"] <= max_plan:
    bad.append("indi counted %s plan deadline misses (at most %d)" % (indi["plan_deadline_misses"], max_plan))
for attack in floods:
    reader = {"command": "plant", "state": "indi"}[attack]
    r = json.load(open(os.path.join(out, "rogue-%s.json" % attack)))
    written = sum(w["written"] for w in r["writers"].values())
    matched = max(w["matched_max"] for w in r["writers"].values())
    print("rogue %s: %d written, %.0f Hz, partition '%s', at most %d readers matched"
          % (attack, written, r["flood"]["achieved_hz"], r.get("partition", ""), matched))
    if written == 0: bad.append("the %s rogue wrote nothing" % attack)
    seen = d["services"].get(reader, {}).get("rejected")
    if case.endswith("stranger"):
        # The other rogue's monitor readers (keyless: every partition) may match it; no reader
        # of the run may.
        if matched > len(floods) - 1:
            bad.append("%d readers matched the stranger's %s writer" % (matched, attack))
        if seen: bad.append("%s saw %d of the stranger's samples" % (reader, seen))
    elif not seen:
        bad.append("%s counted none of the rogue's %d %ss" % (reader, written, attack))
for b in bad: print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
