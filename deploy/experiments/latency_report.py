#!/usr/bin/python3
"""The latency experiment's table, figure and report, from the run directories latency.sh wrote.

    deploy/experiments/latency_report.py DIR

Reads DIR/experiment.json and, for each DIR/runs/*/, run.json (what the run was), summary.json
(peak pitch and plunge, LCO amplitude, fallback ticks, indi's plan deadline misses), log.db (the
commands and the states their plans were solved from: plan ages) and linkem-stats.json (what the
emulator did). Writes DIR/latency.csv (a row per run), DIR/latency.png (peak pitch, LCO amplitude
and plan deadline misses against the one-way delay) and DIR/report.md.

Plan age of a command [ms]: the command's publish stamp minus that of the state its plan was
solved from (both stamped on a's clock, by indi and the plant), over the commands that used a
plan; plan_age_ticks: the command's own plan_age (ticks of 10 ms). A run whose launch.sh failed,
or whose outputs are missing, keeps its row with what there is and its launch_rc.
"""
import csv
import json
import math
import os
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LCO_REMOVED_DEG = 0.5  # [deg] the tests' criterion: half peak-to-peak pitch over the last second
COLUMNS = [
    "scheme", "delay_ms", "compensation", "plan_age_median_ms", "plan_age_p99_ms",
    "deadline_misses", "fallbacks", "peak_pitch_deg", "peak_plunge_m", "lco_pitch_amplitude_deg",
    "plan_age_ticks_median", "plan_age_ticks_p99", "state_to_plan_median_ms",
    "plan_to_command_median_ms", "jitter_ms", "loss_pct", "compensation_key", "link_packets",
    "link_dropped", "link_late_p99_ms", "launch_rc", "run",
]


def quantile(v, q):
    """Linear interpolation between order statistics (as libs/scheme's percentile)."""
    if not v:
        return float("nan")
    v = sorted(v)
    x = q * (len(v) - 1)
    i = int(math.floor(x))
    j = min(i + 1, len(v) - 1)
    return v[i] + (v[j] - v[i]) * (x - i)


def load_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def plan_ages(db_path):
    """(ages in ms, ages in ticks) of the commands that used a plan."""
    if not os.path.exists(db_path):
        return [], []
    con = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
    try:
        rows = con.execute(
            "SELECT c.publish_ns - s.publish_ns, c.plan_age FROM command c "
            "JOIN plan p ON p.tick = c.plan_tick "
            "JOIN state s ON s.seq = p.seq "
            "WHERE c.plan_tick >= 0 AND c.fallback = 0 AND c.sample_rejected = 0"
        ).fetchall()
    except sqlite3.Error as e:
        sys.exit(f"latency_report: {db_path}: {e}")
    finally:
        con.close()
    return [r[0] * 1e-6 for r in rows], [float(r[1]) for r in rows]


def row_of(run_dir):
    meta = load_json(os.path.join(run_dir, "run.json"))
    if meta is None:
        return None
    s = load_json(os.path.join(run_dir, "summary.json")) or {}
    link = load_json(os.path.join(run_dir, "linkem-stats.json")) or {}
    ages_ms, ages_ticks = plan_ages(os.path.join(run_dir, "log.db"))
    indi = s.get("distributed", {}).get("services", {}).get("indi", {}).get("status", {})
    lat = s.get("latency_ms", {})
    nan = float("nan")
    dirs = [link.get(d, {}) for d in ("a_to_b", "b_to_a")]
    return {
        "scheme": meta["scheme"],
        "delay_ms": meta["delay_ms"],
        "compensation": "true" if meta["compensation"] else "false",
        "plan_age_median_ms": quantile(ages_ms, 0.5),
        "plan_age_p99_ms": quantile(ages_ms, 0.99),
        "deadline_misses": indi.get("plan_deadline_misses", ""),
        "fallbacks": s.get("fallback_ticks", ""),
        "peak_pitch_deg": s.get("peak_pitch_deg", nan),
        "peak_plunge_m": s.get("peak_plunge_m", nan),
        "lco_pitch_amplitude_deg": s.get("lco_pitch_amplitude_deg", nan),
        "plan_age_ticks_median": quantile(ages_ticks, 0.5),
        "plan_age_ticks_p99": quantile(ages_ticks, 0.99),
        "state_to_plan_median_ms": lat.get("state_to_plan", {}).get("median", nan),
        "plan_to_command_median_ms": lat.get("plan_to_command", {}).get("median", nan),
        "jitter_ms": meta["jitter_ms"],
        "loss_pct": meta["loss_pct"],
        "compensation_key": meta["compensation_key"],
        "link_packets": sum(d.get("packets", 0) for d in dirs),
        "link_dropped": sum(d.get("dropped", 0) for d in dirs),
        "link_late_p99_ms": max((d.get("late_ms", {}).get("p99", 0.0) for d in dirs), default=nan),
        "launch_rc": meta["launch_rc"],
        "run": os.path.basename(run_dir),
    }


def fmt(v, spec=".3f"):
    if isinstance(v, float):
        return "-" if math.isnan(v) else format(v, spec)
    return str(v)


def series(rows):
    out = {}
    for r in rows:
        out.setdefault((r["scheme"], r["compensation"]), []).append(r)
    for v in out.values():
        v.sort(key=lambda r: r["delay_ms"])
    return out


def plot(rows, path):
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    panels = [("peak_pitch_deg", "peak pitch (deg)"),
              ("lco_pitch_amplitude_deg", "LCO amplitude, last 1 s (deg)"),
              ("deadline_misses", "plan deadline misses (indi)")]
    for (scheme, comp), rs in sorted(series(rows).items()):
        x = [r["delay_ms"] for r in rs]
        style = "-" if comp == "true" else "--"
        label = f"{scheme}, compensation {comp}"
        for ax, (key, _) in zip(axes, panels):
            y = [float(r[key]) if r[key] != "" else float("nan") for r in rs]
            ax.plot(x, y, style, marker="o", label=label)
    for ax, (_, ylabel) in zip(axes, panels):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[1].axhline(LCO_REMOVED_DEG, color="grey", lw=0.8, ls=":")
    axes[1].set_yscale("log")
    axes[2].set_xlabel("one-way delay (ms), both directions")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def report(out_dir, exp, rows):
    lines = ["# Latency experiment", ""]
    lines.append(f"Command: `{exp.get('command', '?')}`  ")
    lines.append(f"Commit {exp.get('commit', '?')}, started {exp.get('started_utc', '?')}, "
                 f"finished {exp.get('finished_utc', '?')}; {exp.get('cpus', '?')} CPUs, load "
                 f"average {exp.get('loadavg_before', '?')} before, "
                 f"{exp.get('loadavg_after', '?')} after.")
    lines.append("")
    if exp.get("compensation_key") == "unsupported":
        lines.append("This build does not know `realtime.latency_compensation`: the runs went "
                     "without it, so the `true` and `false` rows are the same controller (they "
                     "differ by the machine's noise only).")
        lines.append("")
    lines.append(f"Each run: {exp.get('duration_s', '?')} s realtime, the NMPC worker in a "
                 "network namespace of its own, gustguard-linkem on the veth adding the one-way "
                 f"delay to both directions, jitter {exp.get('jitter_ms', 0)} ms, loss "
                 f"{exp.get('loss_pct', 0)} %. LCO removed: amplitude below {LCO_REMOVED_DEG} "
                 "deg over the last second.")
    lines.append("")
    head = ["scheme", "compensation", "delay (ms)", "plan age median / p99 (ms)",
            "deadline misses", "fallback ticks", "peak pitch (deg)", "peak plunge (m)",
            "LCO (deg)", "launch"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for (scheme, comp), rs in sorted(series(rows).items()):
        for r in rs:
            lines.append("| " + " | ".join([
                scheme, comp, fmt(r["delay_ms"], "g"),
                f"{fmt(r['plan_age_median_ms'], '.1f')} / {fmt(r['plan_age_p99_ms'], '.1f')}",
                fmt(r["deadline_misses"]), fmt(r["fallbacks"]), fmt(r["peak_pitch_deg"]),
                fmt(r["peak_plunge_m"], ".4f"), fmt(r["lco_pitch_amplitude_deg"], ".4f"),
                "ok" if r["launch_rc"] == 0 else f"exit {r['launch_rc']}"]) + " |")
    lines.append("")
    lines.append("## Largest delay with the LCO removed")
    lines.append("")
    for (scheme, comp), rs in sorted(series(rows).items()):
        ok = [r["delay_ms"] for r in rs if r["launch_rc"] == 0 and
              not math.isnan(r["lco_pitch_amplitude_deg"]) and
              r["lco_pitch_amplitude_deg"] < LCO_REMOVED_DEG]
        # The largest delay below which every delay tried removed the LCO.
        largest = None
        for r in rs:
            if r["delay_ms"] in ok:
                largest = r["delay_ms"]
            else:
                break
        zero = next((r for r in rs if r["delay_ms"] == 0), None)
        within = ""
        if zero is not None:
            worst = max((abs(r["peak_pitch_deg"] - zero["peak_pitch_deg"]) for r in rs
                         if r["delay_ms"] <= 5), default=float("nan"))
            within = f"; up to 5 ms, peak pitch within {fmt(worst)} deg of the zero-delay run"
        lines.append(f"- {scheme}, compensation {comp}: "
                     f"{'none' if largest is None else fmt(largest, 'g') + ' ms'} of those tried"
                     f"{within}.")
    lines.append("")
    lines.append("![peak pitch, LCO amplitude and deadline misses against delay](latency.png)")
    lines.append("")
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(lines))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out_dir = sys.argv[1]
    exp = load_json(os.path.join(out_dir, "experiment.json"))
    if exp is None:
        sys.exit(f"latency_report: {out_dir}/experiment.json: file not found")
    runs = os.path.join(out_dir, "runs")
    rows = [r for r in (row_of(os.path.join(runs, d)) for d in sorted(os.listdir(runs))) if r]
    if not rows:
        sys.exit(f"latency_report: {runs}: no run with a run.json")
    with open(os.path.join(out_dir, "latency.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in sorted(rows, key=lambda r: (r["scheme"], r["compensation"], r["delay_ms"])):
            w.writerow({k: fmt(v, ".6g") if isinstance(v, float) else v for k, v in r.items()})
    plot(rows, os.path.join(out_dir, "latency.png"))
    report(out_dir, exp, rows)


if __name__ == "__main__":
    main()
