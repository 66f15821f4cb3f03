#!/usr/bin/env python3
"""The report of a soak (tests/bench/soak.sh): OUT_DIR/samples.csv and the run in OUT_DIR/run.

  tests/bench/soak_report.py OUT_DIR SKIP_S MAX_RSS_SLOPE_MB_PER_H|"" LAUNCH_EXIT [UNTIL_STOPPED [GUST_EVERY_S]]

Writes OUT_DIR/soak.json and prints the table; exit 1 when a service's RSS slope is above the
maximum (if one is given) or launch.sh did not exit 0; with UNTIL_STOPPED 1 also when the run
was not ended by its stop as a planned end (summary.json's until_stopped, the last sample seen)
or its windows do not cover it (one per window of GUST_EVERY_S, else of summary.json's length).
"""
import csv, json, os, sqlite3, sys
out, skip_s, max_slope, launch_rc = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
until_stopped = len(sys.argv) > 5 and sys.argv[5] == "1"
gust_every = float(sys.argv[6]) if len(sys.argv) > 6 and sys.argv[6] else None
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
        "end_of_run_seen": dist.get("end_of_run_seen"),
        "until_stopped": dist.get("until_stopped"),
        "windows": sm.get("windows"),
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
win = r.get("windows") or {}
wl = win.get("windows") or []
if wl:
    # Each window's figures: the worst and the last, and every window when there are few.
    print("windows of %g s: %d; peak pitch %.3f..%.3f deg, LCO at each window's end %.4f..%.4f deg (last %.4f)" % (
        win["window_s"], len(wl), min(w["peak_pitch_deg"] for w in wl), max(w["peak_pitch_deg"] for w in wl),
        min(w["lco_pitch_amplitude_deg"] for w in wl), max(w["lco_pitch_amplitude_deg"] for w in wl),
        wl[-1]["lco_pitch_amplitude_deg"]))
bad = []
if until_stopped:
    us = r.get("until_stopped") or {}
    end = us.get("ended_at_s")
    if end is None:
        bad.append("summary.json has no until_stopped.ended_at_s: the run did not end at its stop")
    else:
        print("until stopped: ended at %.3f s" % end)
        if not r.get("end_of_run_seen"):
            bad.append("the run's last sample (%.3f s) is not in the record" % end)
        w_s = gust_every or win.get("window_s")
        if w_s:
            want = int((end + 0.0005) // w_s) + 1
            if len(wl) != want or (gust_every and win.get("window_s") != gust_every):
                bad.append("%d windows of %s s, expected %d of %g s up to %.3f s" % (
                    len(wl), win.get("window_s"), want, w_s, end))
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
