#!/usr/bin/env bash
# Soak: the headline scenario in realtime for DURATION, with every service's memory, open files
# and threads sampled as it runs, and the slope of each reported.
#
#   tests/bench/soak.sh DURATION OUT_DIR [--interval S] [--scenario FILE] [--bin DIR]
#                       [--max-rss-slope MB_PER_H] [--skip-s S] [-- LAUNCH_ARGS...]
#
# DURATION: seconds, or with a unit: 90s, 10m, 1h. The scenario (default: the headline,
# deploy/scenarios/indi_robust_nmpc_online_g4.yaml) is copied to OUT_DIR/scenario.yaml with that
# duration_s and run by `deploy/launch.sh --clock realtime --keep-awake --out OUT_DIR/run` (extra
# launch.sh options after --). Every --interval S (default 5) while the plant runs, each
# service's VmRSS and Threads (/proc/PID/status) and open files (/proc/PID/fd) go into
# OUT_DIR/samples.csv (t_s,service,pid,rss_kb,fds,threads). Then OUT_DIR/soak.json and a table:
# per service the least-squares slope of each after the first --skip-s S (default 60) [MB/h,
# files/h, threads/h] and its range; the run's plan deadline misses, fallback ticks, states
# recorded, log.db size; the hops (state -> command, state -> plan, plan -> command) median, p99
# and max per 10 minutes from log.db. Samples end when the plant does: the logger's end-of-run
# rebuild is not the run.
# Exit: 0; 1 the run failed or a service's RSS slope is above --max-rss-slope; 2 bad arguments.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
die() { echo "soak.sh: $*" >&2; exit 2; }
[ $# -ge 2 ] || die "usage: soak.sh DURATION OUT_DIR [--interval S] [--scenario FILE] [--bin DIR] [--max-rss-slope MB_PER_H] [--skip-s S] [-- LAUNCH_ARGS...]"
duration=$1 out=$2
shift 2
interval=5 scenario="$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" bin="" max_slope=""
skip_s=60
launch_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --interval|--scenario|--bin|--max-rss-slope|--skip-s) [ $# -ge 2 ] || die "$1 needs a value" ;;
  esac
  case "$1" in
    --interval) interval=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --max-rss-slope) max_slope=$2; shift 2 ;;
    --skip-s) skip_s=$2; shift 2 ;;
    --) shift; launch_args=("$@"); break ;;
    *) die "unknown argument '$1'" ;;
  esac
done
case "$duration" in
  *h) secs=$(python3 -c "print(float('${duration%h}') * 3600)" 2>/dev/null) ;;
  *m) secs=$(python3 -c "print(float('${duration%m}') * 60)" 2>/dev/null) ;;
  *s) secs=$(python3 -c "print(float('${duration%s}'))" 2>/dev/null) ;;
  *) secs=$(python3 -c "print(float('$duration'))" 2>/dev/null) ;;
esac
[ -n "${secs:-}" ] && python3 -c "import sys; sys.exit(0 if 1 <= $secs <= 86400 else 1)" ||
  die "DURATION: seconds 1..86400, or 90s, 10m, 1h; not '$duration'"
[[ $interval =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "--interval takes seconds, not '$interval'"
[[ $skip_s =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "--skip-s takes seconds, not '$skip_s'"
[ -z "$max_slope" ] || [[ $max_slope =~ ^[0-9]+(\.[0-9]+)?$ ]] ||
  die "--max-rss-slope takes MB per hour, not '$max_slope'"
[ -f "$scenario" ] || die "--scenario $scenario: no such file"
mkdir -p "$out"
out=$(cd "$out" && pwd)
rm -rf "$out/run" "$out/samples.csv" "$out/soak.json"
# The scenario with the soak's duration (every other key as it is).
python3 - "$scenario" "$out/scenario.yaml" "$secs" <<'EOF'
import re, sys
src, dst, secs = sys.argv[1], sys.argv[2], float(sys.argv[3])
text = open(src).read()
line = "duration_s: %g" % secs
text, n = re.subn(r"(?m)^duration_s:.*$", line, text)
if n == 0:
    text = line + "\n" + text
open(dst, "w").write(text)
EOF
# log.db stays as it is for the hops below (compressed at the end, its size reported both ways).
args=(--scenario "$out/scenario.yaml" --out "$out/run" --clock realtime --keep-awake --compress no)
if [ -n "$bin" ]; then args+=(--bin "$bin"); fi
args+=("${launch_args[@]}")
echo "soak.sh: deploy/launch.sh ${args[*]} ($secs s), sampling every $interval s into $out/samples.csv" >&2
"$root/deploy/launch.sh" "${args[@]}" > "$out/launch.log" 2>&1 &
launch=$!
stop() { kill -INT "$launch" 2>/dev/null || true; wait "$launch" 2>/dev/null || true; }
trap 'echo "soak.sh: interrupted" >&2; stop; exit 130' INT TERM

echo "t_s,service,pid,rss_kb,fds,threads" > "$out/samples.csv"
t0=${EPOCHREALTIME/[.,]/}
plant_seen=0
while kill -0 "$launch" 2>/dev/null; do
  now=${EPOCHREALTIME/[.,]/}
  t=$(( (now - t0) / 1000 ))
  ts=$(printf '%d.%03d' $((t / 1000)) $((t % 1000)))
  plant_alive=0
  if [ -f "$out/run/services.txt" ]; then
    # The newest pid of each service (a restarted one has a line per start).
    declare -A pids=()
    while read -r svc p _; do pids[$svc]=$p; done < "$out/run/services.txt"
    for svc in "${!pids[@]}"; do
      p=${pids[$svc]}
      [ -r "/proc/$p/status" ] || continue
      rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$p/status" 2>/dev/null || true)
      thr=$(awk '/^Threads:/ { print $2 }' "/proc/$p/status" 2>/dev/null || true)
      fds=$(ls "/proc/$p/fd" 2>/dev/null | wc -l)
      [ -n "$rss" ] && [ -n "$thr" ] || continue
      if [ "$svc" = plant ]; then plant_alive=1; plant_seen=1; fi
      echo "$ts,$svc,$p,$rss,$fds,$thr" >> "$out/samples.csv"
    done
    unset pids
  fi
  # The run is over when the plant is: what follows is the logger's rebuild of the outputs.
  if [ $plant_seen = 1 ] && [ $plant_alive = 0 ]; then break; fi
  sleep "$interval"
done
rc=0
wait "$launch" || rc=$?
trap - INT TERM
echo "soak.sh: launch.sh exited $rc (its output: $out/launch.log)" >&2

verdict=0
python3 - "$out" "$skip_s" "${max_slope:-}" "$rc" <<'EOF' || verdict=$?
import csv, json, os, sqlite3, sys
out, skip_s, max_slope, launch_rc = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
rows = list(csv.DictReader(open(os.path.join(out, "samples.csv"))))
# The run is the plant's: a sample after its last one is the logger's rebuild of the outputs.
plant_t = [float(r["t_s"]) for r in rows if r["service"] == "plant"]
if plant_t:
    rows = [r for r in rows if float(r["t_s"]) <= max(plant_t)]

def slope(ts, ys):
    # Least squares, per hour.
    n = len(ts)
    if n < 3:
        return None
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    if sxx == 0:
        return None
    return 3600.0 * sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / sxx

services = {}
for r in rows:
    services.setdefault(r["service"], []).append(r)
report = {"samples_csv": "samples.csv", "skip_s": skip_s, "launch_exit": launch_rc,
          "services": {}}
for svc, rs in sorted(services.items()):
    late = [r for r in rs if float(r["t_s"]) >= skip_s]
    ts = [float(r["t_s"]) for r in late]
    e = {"samples": len(rs), "samples_fitted": len(late)}
    for key, scale, name in (("rss_kb", 1 / 1024.0, "rss_mb"), ("fds", 1.0, "fds"),
                             ("threads", 1.0, "threads")):
        ys = [float(r[key]) * scale for r in late]
        allv = [float(r[key]) * scale for r in rs]
        e[name] = {"first": allv[0] if allv else None, "last": allv[-1] if allv else None,
                   "min": min(allv) if allv else None, "max": max(allv) if allv else None,
                   "slope_per_h": slope(ts, ys)}
    report["services"][svc] = e

run = os.path.join(out, "run")
summary_path = os.path.join(run, "summary.json")
if os.path.exists(summary_path):
    sm = json.load(open(summary_path))
    dist = sm.get("distributed", {})
    svcs = dist.get("services", {})
    report["run"] = {
        "duration_s": sm.get("duration_s"),
        "plan_deadline_misses": svcs.get("indi", {}).get("status", {}).get("plan_deadline_misses"),
        "deadline_misses": {s: v.get("deadline_misses") for s, v in svcs.items()},
        "nmpc_skipped_ticks": svcs.get("nmpc", {}).get("status", {}).get("skipped_ticks"),
        "plant_overruns": svcs.get("plant", {}).get("status", {}).get("overruns"),
        "fallback_ticks": sm.get("fallback_ticks"),
        "states": dist.get("samples", {}).get("state"),
        "expected_samples": dist.get("expected_samples"),
        "missing_state_seqs": dist.get("missing_state_seqs"),
        "lco_pitch_amplitude_deg": sm.get("lco_pitch_amplitude_deg"),
        "latency_ms": sm.get("latency_ms"),
    }
sizes = {}
for f in ("log.db", "trajectory.csv"):
    p = os.path.join(run, f)
    if os.path.exists(p):
        sizes[f] = os.path.getsize(p)
report["bytes"] = sizes

# The hops per 10 minutes of simulated time, from the publish stamps in log.db.
def pct(v, q):
    if not v:
        return None
    v = sorted(v)
    pos = q * (len(v) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (pos - lo) * (v[hi] - v[lo])

db_path = os.path.join(run, "log.db")
windows = []
if os.path.exists(db_path):
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    hops = {}
    queries = {
        "state_to_command": "SELECT c.seq, (c.publish_ns - s.publish_ns) * 1e-6 FROM command c "
                            "JOIN state s ON s.seq = c.seq WHERE c.sample_rejected = 0 AND "
                            "s.sample_rejected = 0",
        "state_to_plan": "SELECT p.seq, (p.publish_ns - s.publish_ns) * 1e-6 FROM plan p "
                         "JOIN state s ON s.seq = p.seq WHERE p.sample_rejected = 0 AND "
                         "s.sample_rejected = 0",
        "plan_to_command": "SELECT seq, (publish_ns - plan_publish_ns) * 1e-6 FROM command "
                           "WHERE sample_rejected = 0 AND plan_publish_ns != 0",
    }
    for hop, q in queries.items():
        for seq, ms in db.execute(q):
            hops.setdefault(int(seq) // 600000, {}).setdefault(hop, []).append(ms)
    for w in sorted(hops):
        e = {"from_s": w * 600, "to_s": (w + 1) * 600}
        for hop, v in sorted(hops[w].items()):
            e[hop] = {"median": pct(v, 0.5), "p99": pct(v, 0.99), "max": max(v), "n": len(v)}
        windows.append(e)
report["hops_per_10_min"] = windows
json.dump(report, open(os.path.join(out, "soak.json"), "w"), indent=2)

def f(x, fmt="%.2f"):
    return "-" if x is None else fmt % x
print("service   samples  RSS first..last [MB]  RSS slope [MB/h]  fds first..last  fd slope [/h]  threads  thread slope [/h]")
for svc, e in report["services"].items():
    print("%-9s %7d  %7s..%-7s        %10s   %5s..%-5s   %10s     %3s..%-3s  %10s" % (
        svc, e["samples"], f(e["rss_mb"]["first"], "%.1f"), f(e["rss_mb"]["last"], "%.1f"),
        f(e["rss_mb"]["slope_per_h"]), f(e["fds"]["first"], "%.0f"), f(e["fds"]["last"], "%.0f"),
        f(e["fds"]["slope_per_h"], "%.1f"), f(e["threads"]["first"], "%.0f"),
        f(e["threads"]["last"], "%.0f"), f(e["threads"]["slope_per_h"], "%.1f")))
r = report.get("run", {})
print("plan deadline misses %s, fallback ticks %s, nmpc skipped ticks %s, plant overruns %s, states %s of %s, log.db %s MB, trajectory.csv %s MB" % (
    r.get("plan_deadline_misses"), r.get("fallback_ticks"), r.get("nmpc_skipped_ticks"),
    r.get("plant_overruns"), r.get("states"), r.get("expected_samples"),
    f(sizes.get("log.db", 0) / 1e6, "%.1f"), f(sizes.get("trajectory.csv", 0) / 1e6, "%.1f")))
dur = r.get("duration_s") or 0
if dur and "log.db" in sizes:
    print("record: log.db %.1f MB per minute, %.2f GB per hour" % (
        sizes["log.db"] / 1e6 / dur * 60, sizes["log.db"] / 1e9 / dur * 3600))
for w in windows:
    print("  %5d..%5d s: " % (w["from_s"], w["to_s"]) + "; ".join(
        "%s median %.3f p99 %.3f max %.3f ms (n %d)" % (h, v["median"], v["p99"], v["max"], v["n"])
        for h, v in w.items() if isinstance(v, dict)))
bad = []
if max_slope:
    for svc, e in report["services"].items():
        s = e["rss_mb"]["slope_per_h"]
        if s is not None and s > float(max_slope):
            bad.append("%s RSS slope %.2f MB/h > %s" % (svc, s, max_slope))
if launch_rc not in (0,):
    bad.append("launch.sh exited %d" % launch_rc)
for b in bad:
    print("soak.sh: FAIL: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
# The record as a long run keeps it: log.db compressed (zstd -3, as launch.sh --compress).
if [ -f "$out/run/log.db" ] && command -v zstd > /dev/null; then
  zstd -q -3 -T0 --rm -f "$out/run/log.db" -o "$out/run/log.db.zst" &&
    echo "soak.sh: log.db.zst $(stat -c %s "$out/run/log.db.zst") bytes" >&2
fi
exit $verdict
