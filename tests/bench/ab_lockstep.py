#!/usr/bin/env python3
"""Two source trees, each built, run against each other: the headline scenario in-process and
in lockstep over DDS, interleaved (the order alternates every round), with each tree's own
gustguard-sim, deploy/launch.sh and build/bin.

    tests/bench/ab_lockstep.py BASE_ROOT NEW_ROOT [ROUNDS=16]

A base tree for a commit: `git worktree add /tmp/base REV`, then build it there
(`deploy/build.sh`, or only the targets gustguard-sim, -plant, -indi, -nmpc, -bound, -logger).
Per round and tree: the in-process wall time (manifest.json wall_time_s), the lockstep run time
(summary.json distributed.run_wall_s: start barrier to last sample), their ratio, and the CPU time
of launch.sh with every service it started (start-up and end of run included). stdout: each
tree's medians and values, then new / base of the medians; --json FILE writes everything.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile

SCENARIO = "deploy/scenarios/indi_robust_nmpc_online_g4.yaml"


def one(root, tmp):
    sim_dir, dds_dir = os.path.join(tmp, "sim"), os.path.join(tmp, "dds")
    subprocess.run([os.path.join(root, "build/bin/gustguard-sim"), "--scenario", os.path.join(root, SCENARIO),
                    "--out", sim_dir, "--log-level", "warn", "--no-figures"], check=True, capture_output=True)
    sim = json.load(open(os.path.join(sim_dir, "manifest.json")))["wall_time_s"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(["bash", os.path.join(root, "deploy/launch.sh"), "--scenario", os.path.join(root, SCENARIO),
                    "--out", dds_dir, "--bin", os.path.join(root, "build/bin"), "--log-level", "info"],
                   check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    dist = json.load(open(os.path.join(dds_dir, "summary.json")))["distributed"]["run_wall_s"]
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return {"inprocess_s": sim, "lockstep_s": dist, "ratio": dist / sim, "launch_cpu_s": cpu}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base_root")
    ap.add_argument("new_root")
    ap.add_argument("rounds", nargs="?", type=int, default=16)
    ap.add_argument("--json", help="write every run and the medians here")
    a = ap.parse_args(argv[1:])
    trees = {"base": os.path.abspath(a.base_root), "new": os.path.abspath(a.new_root)}
    rounds, json_out = a.rounds, a.json
    for name, root in trees.items():
        for exe in ("gustguard-sim", "gustguard-plant", "gustguard-indi", "gustguard-nmpc", "gustguard-bound",
                    "gustguard-logger"):
            if not os.access(os.path.join(root, "build/bin", exe), os.X_OK):
                sys.exit(f"ab_lockstep.py: {name}: no {root}/build/bin/{exe} (build that tree first)")
    runs = {name: [] for name in trees}
    for r in range(rounds):
        for name in (["base", "new"] if r % 2 == 0 else ["new", "base"]):
            tmp = tempfile.mkdtemp(prefix=f"gg-ab-{name}-")
            try:
                runs[name].append(one(trees[name], tmp))
            finally:
                shutil.rmtree(tmp, ignore_errors=True)
    keys = ("inprocess_s", "lockstep_s", "ratio", "launch_cpu_s")
    med = {name: {k: statistics.median(x[k] for x in runs[name]) for k in keys} for name in trees}
    for name in trees:
        print(f"{name} ({trees[name]}), {rounds} runs: " +
              ", ".join(f"{k} median {med[name][k]:.4f}" for k in keys))
        print("  ratios " + " ".join(f"{x['ratio']:.3f}" for x in runs[name]))
    print("new / base: " + ", ".join(f"{k} {med['new'][k] / med['base'][k]:.4f}" for k in keys))
    if json_out:
        json.dump({"trees": trees, "rounds": rounds, "runs": runs, "medians": med}, open(json_out, "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv)
