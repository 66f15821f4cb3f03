#!/usr/bin/env python3
"""Rewrite the marked blocks of docs/results.md from the suites' report.md files.

    deploy/experiments/update_results.py RESULTS_MD RUNS_DIR

A block is
    <!-- report:SUITE begin -->            the whole report.md of RUNS_DIR/SUITE, title left out
    <!-- report:SUITE#HEADING begin -->    the section of report.md whose `## ` heading starts with HEADING
    ...
    <!-- report:SUITE end -->              (or <!-- report:SUITE#HEADING end -->)
Its contents are replaced by a line naming the suite's command, commit, start time and wall time
(from RUNS_DIR/SUITE/manifest.json) and the report's text. Everything outside the markers is kept as
it is. A block whose report or section is missing is left unchanged and named on stderr; exit 1 then.
"""
import json
import os
import re
import sys

MARK = re.compile(r"^<!-- report:([a-z_]+)(?:#(.*?))? begin -->$")


def section(report, heading):
    lines = report.splitlines()
    if heading is None:
        body = lines[1:] if lines and lines[0].startswith("# ") else lines
        return "\n".join(body).strip("\n")
    for i, l in enumerate(lines):
        if l.startswith("## ") and l[3:].startswith(heading):
            j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ") or lines[k].startswith("# ")), len(lines))
            return "\n".join(lines[i + 1:j]).strip("\n")
    return None


def source_line(runs, suite):
    try:
        m = json.load(open(os.path.join(runs, suite, "manifest.json")))
    except (OSError, ValueError):
        return f"_From `gustguard-sim --suite {suite}`._"
    quick = " --quick" if m.get("suite", {}).get("quick") else ""
    return (f"_From `build/bin/gustguard-sim --suite {suite}{quick}`, commit {m.get('version', '?')}, "
            f"{m.get('start_time', '?')}, {m.get('wall_time_s', 0):.0f} s, workers: {m.get('suite', {}).get('workers', '?')} "
            f"(`deploy/experiments/update-results.sh`)._")


def main():
    path, runs = sys.argv[1], sys.argv[2]
    text = open(path).read().splitlines()
    out, missing, i = [], [], 0
    while i < len(text):
        m = MARK.match(text[i])
        out.append(text[i])
        i += 1
        if not m:
            continue
        suite, heading = m.group(1), m.group(2)
        end = f"<!-- report:{suite}{'#' + heading if heading else ''} end -->"
        j = next((k for k in range(i, len(text)) if text[k] == end), None)
        if j is None:
            sys.exit(f"update_results: {path}: no '{end}' after line {i}")
        try:
            body = section(open(os.path.join(runs, suite, "report.md")).read(), heading)
        except OSError:
            body = None
        if body is None:
            missing.append(f"{suite}#{heading}" if heading else suite)
            out += text[i:j]
        else:
            out += ["", source_line(runs, suite), "", body, ""]
        out.append(text[j])
        i = j + 1
    open(path, "w").write("\n".join(out) + "\n")
    for b in missing:
        print(f"update_results: block {b}: no report or section in {runs}; left as it was", file=sys.stderr)
    sys.exit(1 if missing else 0)


if __name__ == "__main__":
    main()
