#!/usr/bin/env python3
"""Compare run or suite directories against reference ones, exactly ("behaviour unchanged").

  deploy/tools/compare_runs.py REF_DIR NEW_DIR [REF_DIR NEW_DIR ...]

Each pair is a gustguard-sim run directory (trajectory.csv, summary.json) or a suite directory
(summary.json, report.md, runs/<label>/...). Compared:
  - every trajectory.csv column but solve_ms, as text (the writer prints 17 significant digits,
    so equal text is equal doubles);
  - summary.json, every key but measured times (wall_s and any key starting with solve_ms),
    values compared exactly after parsing;
  - report.md, line by line, except the lines that print measured times (the header's wall
    time and the solver table's rows);
  - every runs/<label>/ below a suite directory, the same way, and deviations.csv as text.
Exit status 0 when everything is equal, 1 otherwise (the first differences are printed).
"""
import csv
import json
import os
import sys

TIMING_COLUMNS = {"solve_ms"}


def is_timing_key(k):
    return k == "wall_s" or k.startswith("solve_ms")


def strip_times(o):
    if isinstance(o, dict):
        return {k: strip_times(v) for k, v in o.items() if not is_timing_key(k)}
    if isinstance(o, list):
        return [strip_times(v) for v in o]
    return o


def diff_json(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'new' if k in b else 'reference'}")
            else:
                diff_json(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries against {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diff_json(x, y, f"{path}[{i}]", out)
    elif a != b or type(a) is not type(b):
        out.append(f"{path}: {a!r} against {b!r}")


def compare_summary(ref, new, out):
    with open(ref) as f:
        a = strip_times(json.load(f))
    with open(new) as f:
        b = strip_times(json.load(f))
    diff_json(a, b, os.path.basename(ref), out)


def compare_trajectory(ref, new, out):
    with open(ref) as f:
        ra = list(csv.reader(f))
    with open(new) as f:
        rb = list(csv.reader(f))
    if ra[0] != rb[0]:
        out.append(f"{ref}: columns {ra[0]} against {rb[0]}")
        return 0
    keep = [i for i, c in enumerate(ra[0]) if c not in TIMING_COLUMNS]
    if len(ra) != len(rb):
        out.append(f"{ref}: {len(ra)} rows against {len(rb)}")
    for n, (x, y) in enumerate(zip(ra, rb)):
        for i in keep:
            if x[i] != y[i]:
                out.append(f"{new}: row {n}, column {ra[0][i]}: {x[i]} against {y[i]}")
                return len(ra) - 1
    return len(ra) - 1


def report_lines(path):
    with open(path) as f:
        lines = f.read().splitlines()
    solver = False
    kept = []
    for line in lines:
        if line.startswith("## "):
            solver = line.startswith("## Solver")
        if "Wall time" in line or (solver and line.startswith("| ") and "---" not in line):
            continue
        kept.append(line)
    return kept


def compare_text(ref, new, out, lines=None):
    a = lines(ref) if lines else open(ref).read().splitlines()
    b = lines(new) if lines else open(new).read().splitlines()
    if a != b:
        for n, (x, y) in enumerate(zip(a, b)):
            if x != y:
                out.append(f"{new}: line {n + 1}: {x!r} against {y!r}")
                break
        else:
            out.append(f"{new}: {len(a)} lines against {len(b)}")


def compare_dir(ref, new, out, stats):
    for name in ("summary.json", "trajectory.csv", "report.md", "deviations.csv"):
        r, n = os.path.join(ref, name), os.path.join(new, name)
        if not os.path.exists(r):
            continue
        if not os.path.exists(n):
            out.append(f"{n}: missing")
            continue
        if name == "summary.json":
            compare_summary(r, n, out)
        elif name == "trajectory.csv":
            stats["rows"] += compare_trajectory(r, n, out)
        elif name == "report.md":
            compare_text(r, n, out, report_lines)
        else:
            compare_text(r, n, out)
        stats["files"] += 1
    runs = os.path.join(ref, "runs")
    if os.path.isdir(runs):
        for label in sorted(os.listdir(runs)):
            compare_dir(os.path.join(runs, label), os.path.join(new, "runs", label), out, stats)


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    failed = False
    for ref, new in zip(argv[0::2], argv[1::2]):
        out, stats = [], {"files": 0, "rows": 0}
        compare_dir(ref, new, out, stats)
        status = "equal" if not out else f"{len(out)} differences"
        print(f"{new} against {ref}: {stats['files']} files, {stats['rows']} trajectory rows, {status}")
        for line in out[:20]:
            print("  " + line)
        failed = failed or bool(out)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
