#!/usr/bin/python3
"""Plots a gustguard run directory: plunge and pitch against time, and the two phase portraits
(in the style of the paper's figures 3 and 4).

    deploy/tools/plot_run.py DIR [--compare OTHER_DIR ...]

Writes DIR/time_history.png and DIR/phase_portraits.png. With --compare, the other runs (for
example the open-loop run) are drawn beside this one, labelled by their summary's controller.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(run_dir):
    path = os.path.join(run_dir, "trajectory.csv")
    if not os.path.exists(path):
        sys.exit(f"plot_run: {path}: file not found")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols = {name: [] for name in header}
        for row in reader:
            for name, value in zip(header, row):
                cols[name].append(float(value))
    for key in ("t", "h", "alpha", "hdot", "alphadot"):
        if key not in cols:
            sys.exit(f"plot_run: {path}: column '{key}' missing")
    label = os.path.basename(os.path.normpath(run_dir))
    summary_path = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            s = json.load(f)
        label = s.get("controller", label)
        if s.get("scenario"):
            label = f"{label} ({s['scenario']})"
    return label, cols


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--compare", nargs="*", default=[], help="other run directories to overlay")
    args = ap.parse_args()

    runs = [load(d) for d in args.compare] + [load(args.run_dir)]
    deg = 180.0 / math.pi

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, c in runs:
        axes[0].plot(c["t"], [1e3 * h for h in c["h"]], label=label, lw=1)
        axes[1].plot(c["t"], [deg * a for a in c["alpha"]], label=label, lw=1)
    axes[0].set_ylabel("plunge h [mm]")
    axes[1].set_ylabel("pitch alpha [deg]")
    axes[1].set_xlabel("time [s]")
    for lim in (20, -20):
        axes[1].axhline(lim, color="k", ls="--", lw=0.7)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Gust response: plunge and pitch")
    fig.tight_layout()
    out1 = os.path.join(args.run_dir, "time_history.png")
    fig.savefig(out1, dpi=120)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for label, c in runs:
        axes[0].plot([1e3 * h for h in c["h"]], [1e3 * v for v in c["hdot"]], label=label, lw=0.8)
        axes[1].plot([deg * a for a in c["alpha"]], [deg * v for v in c["alphadot"]], label=label,
                     lw=0.8)
    axes[0].set_xlabel("h [mm]")
    axes[0].set_ylabel("dh/dt [mm/s]")
    axes[1].set_xlabel("alpha [deg]")
    axes[1].set_ylabel("dalpha/dt [deg/s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Phase portraits")
    fig.tight_layout()
    out2 = os.path.join(args.run_dir, "phase_portraits.png")
    fig.savefig(out2, dpi=120)
    print(out1)
    print(out2)


if __name__ == "__main__":
    main()
