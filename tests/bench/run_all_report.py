#!/usr/bin/env python3
"""OUT_DIR/report.md from the outputs tests/bench/run_all.sh left in OUT_DIR.

    tests/bench/run_all_report.py OUT_DIR [--into docs/benchmarks.md]

Every figure beside its ratio to the baseline measured in the same run: the solver against the
first-implementation baseline and the N = 15 run of its sweep, lockstep against in-process,
--keep-awake against none, namespaces against loopback, secure against plain, each delay against
no delay. Steps that were skipped or failed are listed with the reason. --into FILE also writes
the report (without its title, its sections one level down) into FILE between the lines `<!-- run_all report begin -->` and
`<!-- run_all report end -->`, leaving the rest of FILE as it is.
"""
import csv
import json
import math
import os
import statistics
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def f(x, digits=3):
    if x is None:
        return "-"
    if isinstance(x, (int, str)):
        return str(x)
    return f"{x:.{digits}f}"


def ratio(a, b, digits=2):
    return f"{a / b:.{digits}f}" if a is not None and b not in (None, 0) else "-"


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out + [""]


# The checkout's root: the commands are shown relative to it, so that the report names no
# machine's paths.
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def steps(out):
    rows = []
    try:
        with open(os.path.join(out, "steps.tsv")) as fh:
            for line in fh:
                name, file, rc, ms, cmd = line.rstrip("\n").split("\t", 4)
                cmd = cmd.replace(ROOT + "/", "")
                rows.append({"name": name, "file": file, "rc": rc, "s": int(ms) / 1000, "cmd": cmd})
    except OSError:
        pass
    return rows


def nmpc_section(out, quick):
    lines = ["## NMPC solver (`gustguard-bench-nmpc`)", ""]
    runs = [load(os.path.join(out, n)) for n in sorted(os.listdir(out)) if n.startswith("nmpc-") and n[5:-5].isdigit()]
    runs = [r for r in runs if r]
    if runs:
        rows = []
        for i, r in enumerate(runs, 1):
            rows.append([i, f(r.get("median_ms")), f(r.get("p90_ms")), f(r.get("p99_ms")), f(r.get("max_ms")),
                         f(r.get("mean_iterations"), 2), r.get("p99_iterations"), r.get("failures"),
                         f(r.get("baseline_median_ms")), f(r.get("speedup_median"), 1),
                         f(r.get("kernel_clock_median_ms")), f(r.get("kernel_clock_p99_ms")),
                         ratio(r.get("median_ms"), r.get("kernel_clock_median_ms")),
                         ratio(r.get("p99_ms"), r.get("kernel_clock_p99_ms"))])
        lines.append("Wall time per solve, 500 states of a closed-loop G = 4 m/s run (fewer with `--quick`). "
                     "Baseline: the first-implementation solver (cold start, L-BFGS, multiple shooting) on the "
                     "same states in the same process; kernel clock: the tuned solver with Ipopt's `getrusage` "
                     "reaching the kernel. Targets: p99 <= 5 ms, max < 10 ms, 0 failures, speedup >= 5; "
                     "goal median <= 1 ms, p99 <= 3 ms.")
        lines.append("")
        lines += table(["run", "median ms", "p90 ms", "p99 ms", "max ms", "mean it.", "p99 it.", "failures",
                        "baseline median ms", "speedup (baseline / median)", "kernel clock median ms",
                        "kernel clock p99 ms", "median / kernel", "p99 / kernel"], rows)
    sweep = {}
    for n in os.listdir(out):
        if n.startswith("nmpc-h") and n.endswith(".json") and n[6:-5].isdigit():
            r = load(os.path.join(out, n))
            if r:
                sweep[int(n[6:-5])] = r
    dist = load(os.path.join(out, "nmpc-decay.json"))
    if sweep:
        base = sweep.get(15)
        rows = []
        for n in sorted(sweep):
            r = sweep[n]
            rows.append([n, f(r.get("median_ms")), f(r.get("p99_ms")), f(r.get("cpu_median_ms")), f(r.get("cpu_p99_ms")),
                         ratio(r.get("cpu_median_ms"), base and base.get("cpu_median_ms")),
                         ratio(r.get("cpu_p99_ms"), base and base.get("cpu_p99_ms")),
                         f(r.get("mean_iterations"), 2), f(r.get("p99_iterations")), f(r.get("max_iterations")), f(r.get("failures")),
                         f(r.get("loop_peak_alpha_deg"), 3), f(r.get("loop_lco_alpha_deg"), 4)])
        if dist:
            rows.append(["15, `--disturbance decay --decay-s 0.02`", f(dist.get("median_ms")), f(dist.get("p99_ms")),
                         f(dist.get("cpu_median_ms")), f(dist.get("cpu_p99_ms")),
                         ratio(dist.get("cpu_median_ms"), base and base.get("cpu_median_ms")),
                         ratio(dist.get("cpu_p99_ms"), base and base.get("cpu_p99_ms")),
                         f(dist.get("mean_iterations"), 2), dist.get("p99_iterations"), dist.get("max_iterations"),
                         dist.get("failures"), f(dist.get("loop_peak_alpha_deg"), 3),
                         f(dist.get("loop_lco_alpha_deg"), 4)])
        lines.append("Horizon sweep (`--horizon N --no-baseline --no-clock-pass`); ratios against the N = 15 run "
                     "of the same sweep (thread CPU time). Loop: the benchmark's nominal-NMPC closed loop at that N.")
        lines.append("")
        lines += table(["N", "median ms", "p99 ms", "CPU median ms", "CPU p99 ms", "CPU median / N=15",
                        "CPU p99 / N=15", "mean it.", "p99 it.", "max it.", "failures",
                        "loop peak pitch deg", "loop LCO deg"], rows)
        lines += sweep_fit(sweep)
    return lines if len(lines) > 2 else []


def least_squares(xs, ys):
    # (intercept, slope) of the straight line through (xs, ys)
    mx, my = statistics.mean(xs), statistics.mean(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def sweep_fit(sweep):
    pts = [(n, r.get("median_ms"), r.get("p99_ms")) for n, r in sorted(sweep.items())
           if r.get("median_ms") and r.get("p99_ms")]
    if len(pts) < 3:
        return []
    ns = [p[0] for p in pts]
    out = []
    for name, ys in (("median", [p[1] for p in pts]), ("p99", [p[2] for p in pts])):
        _, k = least_squares([math.log(n) for n in ns], [math.log(y) for y in ys])
        a, b = least_squares(ns, ys)
        out.append(f"{name} ~ N^{k:.2f} ({a:.2f} ms plus {b:.3f} ms per step)")
    return [f"Least squares over N = {', '.join(map(str, ns))} (wall time): " + "; ".join(out) + ".", ""]


def hop(lat, name, key):
    return (lat or {}).get(name, {}).get(key)


def dist_section(out):
    plain, awake = load(os.path.join(out, "dist.json")), load(os.path.join(out, "dist-awake.json"))
    if not plain and not awake:
        return []
    lines = ["## Distributed run (`tests/system/bench_distributed.sh`)", ""]
    rows = []
    for label, d in (("without --keep-awake", plain), ("with --keep-awake", awake)):
        if not d:
            continue
        ls = d["lockstep"]
        rows.append([label, len(ls["ratio"]), f(med(ls["inprocess_wall_s"])), f(med(ls["distributed_wall_s"])),
                     ", ".join(f(x) for x in ls["ratio"]), f(ls["ratio_median"])])
    lines.append("Lockstep, headline scenario (5 s simulated): distributed run time (start barrier to the last "
                 "sample) against the in-process run of the same pair. Target: ratio <= 1.5. (The busy loops "
                 "of --keep-awake do not run in lockstep.)")
    lines.append("")
    lines += table(["set", "pairs", "in-process median s", "distributed median s", "ratios", "ratio median"], rows)
    rt = [(label, d["realtime"]) for label, d in (("none", plain), ("--keep-awake", awake)) if d]
    base = rt[0][1] if rt and rt[0][0] == "none" else None
    def row(name, get, digits=3):
        vals = [get(r) for _, r in rt]
        cells = [f(v, digits) if not isinstance(v, int) else str(v) for v in vals]
        if base is not None and len(vals) == 2:
            num = all(isinstance(v, (int, float)) for v in vals)
            cells.append(ratio(vals[1], vals[0]) if num else "-")
        return [name] + cells
    nm = lambda r: r.get("nmpc") or {}
    rows = [
        row("indi hop state -> command, median ms", lambda r: hop(r["latency_ms"], "state_to_command", "median")),
        row("indi hop p99 ms (target <= 0.2)", lambda r: hop(r["latency_ms"], "state_to_command", "p99")),
        row("indi hop max ms", lambda r: hop(r["latency_ms"], "state_to_command", "max")),
        row("state -> plan median ms (with the solve)", lambda r: hop(r["latency_ms"], "state_to_plan", "median")),
        row("state -> plan p99 ms", lambda r: hop(r["latency_ms"], "state_to_plan", "p99")),
        row("NMPC solve median ms", lambda r: nm(r).get("solve_ms_median")),
        row("NMPC solve p99 ms", lambda r: nm(r).get("solve_ms_p99")),
        row("solves stopped by the budget", lambda r: nm(r).get("time_limited")),
        row("plan deadline misses, indi (target 0)", lambda r: r["indi_plan_deadline_misses"]),
        row("offered deadline misses, worker", lambda r: r["nmpc_offered_deadline_misses"]),
        row("fallback ticks", lambda r: r["indi_fallback_ticks"]),
        row("plant periods late", lambda r: r["plant_overruns"]),
        row("held / zeroed commands", lambda r: f"{r['plant_command_held']} / {r['plant_command_zeroed']}"),
        row("states logged", lambda r: r["states_logged"]),
        row("LCO amplitude deg", lambda r: r["lco_pitch_amplitude_deg"], 4),
    ]
    dur = rt[0][1]["duration_s"] if rt else "?"
    lines.append(f"Realtime, headline scenario, {f(dur, 0)} s (plant, indi, bound, worker on SCHED_FIFO, pinned). "
                 "Ratio: --keep-awake against none, same script run.")
    lines.append("")
    head = ["figure"] + [label for label, _ in rt] + (["keep-awake / none"] if base is not None and len(rt) == 2 else [])
    lines += table(head, rows)
    return lines


def multihost_section(out):
    d = load(os.path.join(out, "multihost.json"))
    if not d:
        return []
    lo = d["lo"]["median"]
    rows = []
    for k, label in (("lo", "loopback"), ("peers", "namespaces, initial peers"), ("ds", "namespaces, Discovery Server")):
        m = d[k]["median"]
        rows.append([label, len(d[k]["runs"]), f(m["run_wall_s"]), ratio(m["run_wall_s"], lo["run_wall_s"], 3),
                     f(m.get("start_barrier_s")), f(m["plan_to_command_median_ms"]),
                     ratio(m["plan_to_command_median_ms"], lo["plan_to_command_median_ms"]),
                     f(m["state_to_plan_median_ms"])])
    return ["## Across network namespaces (`tests/system/bench_multihost.sh`)", "",
            "Lockstep, headline scenario, the worker in a namespace of its own (medians of the runs).", ""] + \
        table(["variant", "runs", "run wall s", "/ loopback", "start barrier s", "plan -> command ms",
               "/ loopback", "state -> plan ms"], rows)


def secure_section(out):
    d = load(os.path.join(out, "secure.json"))
    if not d:
        return []
    rows = []
    for v, s in d["variants"].items():
        w = s["run_wall_s"]
        r = s.get("ratio_to_plain_same_round")
        rows.append([v, w["n"], f(w["median"]), f(w["min"]), f(w["max"]), f(s["barrier_s"]["median"]),
                     f(s["launch_wall_s"]["median"], 2),
                     (f(r["median"]) + " (" + ", ".join(f(x) for x in r["values"]) + ")") if r else "-"])
    return ["## DDS Security (`tests/security/bench_secure.sh`)", "",
            "Lockstep, headline scenario, interleaved rounds; one variant per `make-certs.sh --protection` level "
            "(`default` is what `launch.sh --secure` uses). Target: `--secure` run time <= 1.3 x plain.", ""] + \
        table(["variant", "rounds", "run time median s", "min s", "max s", "to the start barrier s",
               "launch.sh wall s", "ratio to plain, same round: median (values)"], rows) + crypto_lines(out)


def crypto_lines(out):
    d = load(os.path.join(out, "crypto.json"))
    if not d:
        return []
    u, c = d["unit"], d["counts"]
    lines = [f"OpenSSL per operation (`tests/security/bench_crypto.sh`, {u['openssl']}): session-key "
             f"derivation median {f(u['session_key_us']['median'])} us, GMAC of {u['bytes']} B "
             f"{f(u['gmac_us']['median'])} us ({f(u['session_key_over_gmac'], 1)} x).", ""]
    if "skipped" in c:
        return lines + [f"Call counts skipped: {c['skipped']}.", ""]
    p = c["per_plant_sample"]
    return lines + table(["one secure run", "calls", "per plant sample", "CPU at the medians ms"], [
        ["session keys (`EVP_PKEY_new_mac_key`)", c["calls"].get("EVP_PKEY_new_mac_key", 0),
         f(p.get("EVP_PKEY_new_mac_key", 0), 2), f(c["session_key_cpu_ms"], 1)],
        ["encrypt/sign (`EVP_EncryptInit`)", c["calls"].get("EVP_EncryptInit", 0),
         f(p.get("EVP_EncryptInit", 0), 2), "-"],
        ["decrypt/verify (`EVP_DecryptInit`)", c["calls"].get("EVP_DecryptInit", 0),
         f(p.get("EVP_DecryptInit", 0), 2), f(c["cipher_cpu_ms"], 1) + " (both)"],
    ]) + (["Session keys by process: " + ", ".join(
        f"{k.replace('gustguard-', '')} {v.get('EVP_PKEY_new_mac_key', 0)}"
        for k, v in sorted(c["calls_by_process"].items(), key=lambda kv: -kv[1].get("EVP_PKEY_new_mac_key", 0))
        if k.startswith("gustguard-")) + ".", ""] if c.get("calls_by_process") else [])


def rtt_section(out):
    d = load(os.path.join(out, "rtt.json"))
    if not d:
        return []
    none = d["no_emulator"]
    rows = [["none (no emulator)", f(none["rtt_median_ms"]), f(none["rtt_p99_ms"]), "-", "-", "-", "-",
             f"{none['lost']} of {none['count']}"]]
    for r in d["delays"]:
        asked = 2 * r["delay_ms"]
        rows.append([f(r["delay_ms"], 0), f(r["rtt_median_ms"]), f(r["rtt_p99_ms"]),
                     ratio(r["rtt_median_ms"], none["rtt_median_ms"]), f(r.get("added_median_ms")),
                     ratio(r.get("added_median_ms"), asked, 3) if asked else "-",
                     f(r["emulator_late_p99_ms"]), f"{r['lost']} of {r['count']}"])
    return ["## DDS round trip across the emulated link (`tests/bench/bench_link_rtt.sh`)", "",
            "A State out, a Plan back, between two namespaces; the emulator delays both directions. "
            "Added: median RTT minus the same run's 0 ms delay.", ""] + \
        table(["one-way delay ms", "RTT median ms", "RTT p99 ms", "median / no emulator", "added median ms",
               "added / asked (2 d)", "emulator late p99 ms", "lost"], rows)


def latency_section(out):
    path = os.path.join(out, "latency", "latency.csv")
    try:
        rows = list(csv.DictReader(open(path)))
    except OSError:
        return []
    num = lambda r, k: float(r[k]) if r.get(k) not in (None, "", "nan") else None
    zero = {(r["scheme"], r["compensation"]): r for r in rows if num(r, "delay_ms") == 0}
    out_rows = []
    for r in rows:
        z = zero.get((r["scheme"], r["compensation"]))
        pa, pz = num(r, "plan_age_median_ms"), z and num(z, "plan_age_median_ms")
        pk, pkz = num(r, "peak_pitch_deg"), z and num(z, "peak_pitch_deg")
        out_rows.append([r["scheme"], r["compensation"], f(num(r, "delay_ms"), 0),
                         f"{f(pa, 1)} / {f(num(r, 'plan_age_p99_ms'), 1)}", ratio(pa, pz),
                         r["deadline_misses"], r["fallbacks"], f(pk, 3),
                         f(pk - pkz, 3) if pk is not None and pkz is not None else "-",
                         f(num(r, "lco_pitch_amplitude_deg"), 4), r.get("launch_rc", "")])
    exp = load(os.path.join(out, "latency", "experiment.json")) or {}
    return ["## Latency experiment (`deploy/experiments/latency.sh`)", "",
            f"Realtime runs of {exp.get('duration_s', '?')} s, the worker across the emulated link. Ratios and "
            "differences against the 0 ms run of the same scheme and compensation setting. Targets: no plan "
            "deadline miss at 0 ms; up to 5 ms with compensation the LCO removed (< 0.5 deg) and the peak "
            "within 0.5 deg of 0 ms.", ""] + \
        table(["scheme", "compensation", "delay ms", "plan age median / p99 ms", "plan age / 0 ms",
               "deadline misses", "fallback ticks", "peak pitch deg", "peak - 0 ms", "LCO deg", "launch rc"], out_rows)


def suites_section(out):
    rows = []
    for s in ("paper", "gustmap"):
        m = load(os.path.join(out, f"suite-{s}", "manifest.json"))
        if m:
            rows.append([f"`--suite {s}`" + (" --quick" if m.get("suite", {}).get("quick") else ""),
                         f(m["wall_time_s"], 1), m.get("suite", {}).get("workers", "-")])
    if not rows:
        return []
    return ["## In-process study suites (`gustguard-sim --suite`)", "",
            "Wall time (`manifest.json` `wall_time_s`). Target: the paper suite under 60 s.", ""] + \
        table(["suite", "wall s", "workers"], rows)


def main():
    if len(sys.argv) not in (2, 4) or (len(sys.argv) == 4 and sys.argv[2] != "--into"):
        sys.exit(__doc__.split("\n\n")[1])
    out = sys.argv[1]
    host = load(os.path.join(out, "host.json")) or {}
    st = steps(out)
    total = sum(s["s"] for s in st)
    lines = ["# Benchmarks: " + ("quick smoke run (`--quick`: not benchmark figures)" if host.get("quick") else "full run"), ""]
    lines += table(["host", ""], [
        ["date", host.get("started_utc", "?")],
        ["commit", host.get("commit", "?")],
        ["CPU", host.get("cpu_model", "?")],
        ["cores", host.get("cpus", "?")],
        ["kernel", host.get("kernel", "?")],
        ["load average before (1, 5, 15 min)", " ".join(host.get("loadavg_before", []))],
        ["load average after", " ".join(open("/proc/loadavg").read().split()[:3])],
        ["total duration", f"{total / 60:.1f} min"],
    ] + [[f"`{p}`", v] for p, v in sorted(host.get("packages", {}).items())])
    lines += ["## Steps", ""] + table(["step", "status", "duration s", "command"], [
        [s["name"], "ok" if s["rc"] == "0" else ("skipped" if s["rc"] == "skipped" else f"failed (exit {s['rc']})"),
         f(s["s"], 1), f"`{s['cmd']}`" if s["rc"] != "skipped" else s["cmd"]] for s in st])
    for sec in (nmpc_section(out, host.get("quick")), dist_section(out), multihost_section(out),
                secure_section(out), rtt_section(out), latency_section(out), suites_section(out)):
        lines += sec
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(lines))
    if len(sys.argv) == 4 and sys.argv[2] == "--into":
        into(sys.argv[3], "\n".join("#" + l if l.startswith("## ") else l for l in lines[2:]))


def into(path, body):
    begin, end = "<!-- run_all report begin -->", "<!-- run_all report end -->"
    text = open(path).read()
    a, b = text.find(begin), text.find(end)
    if a < 0 or b < a:
        sys.exit(f"run_all_report.py: {path}: no '{begin}' ... '{end}' block to write into")
    with open(path, "w") as fh:
        fh.write(text[:a + len(begin)] + "\n" + body.rstrip("\n") + "\n" + text[b:])


if __name__ == "__main__":
    main()
