#!/usr/bin/env bash
# The realtime headline run under load (docs/benchmarks.md, "Under load"): what the record kept
# and what the loop did, beside a clean run of the same invocation.
#
#   tests/bench/bench_load.sh OUT_DIR [--reps N] [--cases LIST] [--rates LIST] [--bin DIR]
#
# Cases (LIST comma-separated; default clean,nojournal,hogs,flood):
#   clean      the run alone, with the plant's journal (launch.sh's default)
#   nojournal  the run alone, --no-journal: the A/B of the journal's cost, interleaved with clean
#   hogs       two busy loops at normal priority beside it
#   flood      gustguard-rogue (no run key, in the run's partition, read off discovery) flooding
#              commands, states, plans and plant statuses, each at every rate of --rates
#              (default 1000,10000,100000 [Hz])
#   stranger   the same flood at every rate from a rogue that stays out of the run's partition
#              (--stranger: another program on the domain)
#   secure     the flood at the highest rate against a --secure run (the rogue unauthenticated)
# Each run is deploy/launch.sh --scenario deploy/scenarios/indi_robust_nmpc_online_g4.yaml
# --clock realtime; the cases of one repetition run back to back, N repetitions (default 3).
# Writes OUT_DIR/runs.jsonl (one line per run) and prints per case the medians over the
# repetitions: rows, missing truth rows and state seqs, exit code, indi's state->command hop
# (median, p99) [ms] and its ratio to the clean runs' median p99, indi's state and plan deadline
# misses, the LCO, the samples refused (the services' rejected) and the rate the rogue reached.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="" reps=3 cases=clean,nojournal,hogs,flood rates=1000,10000,100000 bin=$root/build/bin
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps=$2; shift 2 ;;
    --cases) cases=$2; shift 2 ;;
    --rates) rates=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -e/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) if [ -z "$out" ]; then out=$1; shift; else echo "bench_load.sh: unknown argument $1" >&2; exit 2; fi ;;
  esac
done
[ -n "$out" ] || { echo "usage: bench_load.sh OUT_DIR [--reps N] [--cases LIST]" >&2; exit 2; }
mkdir -p "$out"
scenario=$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml
export FASTRTPS_DEFAULT_PROFILES_FILE=$root/deploy/qos/loopback.xml
jsonl=$out/runs.jsonl
: > "$jsonl"
hogs=() rogue=""
stop_load() {
  if [ ${#hogs[@]} -gt 0 ]; then kill "${hogs[@]}" 2>/dev/null || true; wait "${hogs[@]}" 2>/dev/null || true; fi
  hogs=()
  if [ -n "$rogue" ]; then kill "$rogue" 2>/dev/null || true; wait "$rogue" 2>/dev/null || true; fi
  rogue=""
}
trap stop_load EXIT
# A domain no run uses (launch.sh refuses a busy one): 170..179, below launch.sh's own range.
free_domain() {
  local d base
  for d in $(seq 170 179); do
    base=$((7400 + 250 * d))
    if ! ss -Huan | awk -v b=$base '{ n = split($4, a, ":"); p = a[n] + 0; if (p >= b && p < b + 250) f = 1 } END { exit !f }'; then
      echo "$d"; return 0
    fi
  done
  return 1
}
run_case() {  # run_case NAME RATE EXTRA_LAUNCH_ARGS...
  local name=$1 rate=$2 dir rc=0 d
  shift 2
  dir=$out/$name-r$rep
  d=$(free_domain)
  case "$name" in
    hogs) for _ in 1 2; do bash -c 'while :; do :; done' & hogs+=($!); done ;;
  esac
  rm -rf -- "$dir"
  "$root/deploy/launch.sh" --scenario "$scenario" --clock realtime --out "$dir" --domain "$d" \
    --bin "$bin" "$@" > "$dir.log" 2>&1 &
  local launcher=$!
  case "$name" in
    flood-*|secure-*|stranger-*)
      # Once the services start (launch.sh has taken the domain): armed by the run's first state
      # sample it sees, or after 8 s (a secure run's states never reach it), until half a second
      # after the run's last state.
      for _ in $(seq 1 300); do [ -e "$dir/logs/plant.log" ] && break; sleep 0.1; done
      local stranger=()
      case "$name" in stranger-*) stranger=(--stranger) ;; esac
      env -u GUSTGUARD_RUN_KEY "$bin/gustguard-rogue" --domain "$d" --attack command,state,plan,status \
        --rate "$rate" "${stranger[@]}" --arm-after 8 --duration 40 --until-end --report "$dir.rogue.json" \
        --log-level warn > "$dir.rogue.log" 2>&1 &
      rogue=$! ;;
  esac
  wait "$launcher" || rc=$?
  stop_load
  python3 - "$dir" "$name" "$rate" "$rc" "$rep" >> "$jsonl" <<'EOF'
import json, os, sys
d, name, rate, rc, rep = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
r = {"case": name, "rate_hz": rate, "rep": rep, "exit": rc}
try:
    s = json.load(open(os.path.join(d, "summary.json")))
    dist = s["distributed"]
    svc = dist.get("services", {})
    indi = svc.get("indi", {}).get("status", {})
    rows = sum(1 for _ in open(os.path.join(d, "trajectory.csv"))) - 1
    lco = s.get("lco_pitch_amplitude_deg")
    r.update({"rows": rows, "missing_truth": dist["missing"]["truth_rows"],
              "missing_state": dist["missing"]["state_seqs"],
              "delivered_state": dist.get("delivered", {}).get("state"),
              "hop_median_ms": s["latency_ms"]["state_to_command"]["median"],
              "hop_p99_ms": s["latency_ms"]["state_to_command"]["p99"],
              "indi_deadline_misses": indi.get("deadline_misses"),
              "plan_deadline_misses": indi.get("plan_deadline_misses"),
              "lco_deg": lco if lco is not None else s.get("over_gaps", {}).get("lco_pitch_amplitude_deg"),
              "lco_over_gaps": lco is None,
              "rejected": {k: v.get("rejected") for k, v in svc.items()},
              "logger_rejected": dist.get("rejected")})
except (OSError, KeyError, ValueError) as e:
    r["error"] = str(e)
try:
    f = json.load(open(d + ".rogue.json"))["flood"]
    r["rogue_hz"] = f["achieved_hz"]
except (OSError, KeyError, ValueError):
    pass
print(json.dumps(r))
EOF
  tail -1 "$jsonl" >&2
}

IFS=, read -r -a case_list <<< "$cases"
IFS=, read -r -a rate_list <<< "$rates"
for rep in $(seq 1 "$reps"); do
  for c in "${case_list[@]}"; do
    case "$c" in
      clean) run_case clean 0 ;;
      nojournal) run_case nojournal 0 --no-journal ;;
      hogs) run_case hogs 0 ;;
      flood) for r in "${rate_list[@]}"; do run_case "flood-$r" "$r"; done ;;
      stranger) for r in "${rate_list[@]}"; do run_case "stranger-$r" "$r"; done ;;
      secure) run_case "secure-${rate_list[-1]}" "${rate_list[-1]}" --secure ;;
      *) echo "bench_load.sh: no case $c" >&2; exit 2 ;;
    esac
  done
done
python3 - "$jsonl" <<'EOF'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
by = {}
for r in runs:
    by.setdefault(r["case"], []).append(r)
def med(v):
    v = [x for x in v if x is not None]
    return statistics.median(v) if v else float("nan")
clean_p99 = med([r.get("hop_p99_ms") for r in by.get("clean", [])])
print("| case | runs | exit codes | rows | missing truth / state | delivered states | hop median / p99 [ms] | p99 / clean | indi state / plan deadline misses | LCO [deg] | rejected (plant, indi, nmpc) | rogue [Hz] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for c, rs in by.items():
    p99 = med([r.get("hop_p99_ms") for r in rs])
    rej = [r.get("rejected", {}) for r in rs]
    print("| %s | %d | %s | %s | %s / %s | %s | %.3f / %.3f | %.2f | %s / %s | %.4f%s | %s | %s |" % (
        c, len(rs), ",".join(str(r["exit"]) for r in rs), med([r.get("rows") for r in rs]),
        med([r.get("missing_truth") for r in rs]), med([r.get("missing_state") for r in rs]),
        med([r.get("delivered_state") for r in rs]),
        med([r.get("hop_median_ms") for r in rs]), p99, p99 / clean_p99 if clean_p99 == clean_p99 else float("nan"),
        med([r.get("indi_deadline_misses") for r in rs]), max([r.get("plan_deadline_misses") or 0 for r in rs]),
        med([r.get("lco_deg") for r in rs]), " (over gaps)" if any(r.get("lco_over_gaps") for r in rs) else "",
        "%s, %s, %s" % (med([x.get("plant") for x in rej]), med([x.get("indi") for x in rej]), med([x.get("nmpc") for x in rej])),
        "%.0f" % med([r.get("rogue_hz") for r in rs]) if any("rogue_hz" in r for r in rs) else "-"))
EOF
