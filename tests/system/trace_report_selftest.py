#!/usr/bin/env python3
"""trace_report.py against a run made up here, whose answers are known:
  tests/system/trace_report_selftest.py   (exit 0: every check held; run by system.TraceReport.*)

The synthetic run: a 1 kHz plant on cpu0 (its timer wake-up, then it wakes indi on cpu1 and
indi's command follows), 200 ms of it, with
  - state 50 three ms late while cpu0 records nothing (the vCPU "not running"),
  - state 120 three ms late while cpu0 keeps recording (the delay is inside the guest),
  - plans 7 ms after their state, but plan 14 after 3 ms and plan 15 after 9.9 ms (a gap of
    16.9 ms), plan 15's solver runnable for 8.1 ms on cpu1 behind "tokio-rt-worker".
"""
import os
import sqlite3
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
OFF = 1_000_000_000_000  # CLOCK_REALTIME - CLOCK_MONOTONIC of the made-up run [ns]
T0 = 100.0               # monotonic time of state 0 [s]


def ev(lines, t, cpu, comm, pid, name, rest):
    lines.append((t, "%16s-%-7d (%7d) [%03d] d..2. %.6f: %s: %s" % (comm, pid, pid, cpu, t, name, rest)))


def build(d):
    lines, states, commands, plans = [], {}, {}, []
    t = T0
    for seq in range(200):
        if seq == 50:
            t += 0.003   # late, cpu0 silent (no event is written for the gap)
        if seq == 120:
            t += 0.003   # late, cpu0 busy: a kworker switches in and out every 0.5 ms
            for k in range(6):
                tk = t - 0.003 + 0.0005 * k
                ev(lines, tk, 0, "bash", 900, "sched_switch",
                   "prev_comm=bash prev_pid=900 prev_prio=120 prev_state=R ==> next_comm=kworker/0:1 next_pid=40 next_prio=120")
        ev(lines, t, 0, "bash", 900, "sched_wakeup", "comm=gustguard-plant pid=500 prio=19 target_cpu=000")
        lines[-1] = (t, lines[-1][1].replace("d..2.", "dNh3."))
        ev(lines, t + 0.000005, 0, "bash", 900, "sched_switch",
           "prev_comm=bash prev_pid=900 prev_prio=120 prev_state=R ==> next_comm=gustguard-plant next_pid=500 next_prio=19")
        states[seq] = int((t + 0.00001) * 1e9) + OFF
        ev(lines, t + 0.00004, 0, "gustguard-plant", 500, "sched_wakeup",
           "comm=gustguard-indi pid=600 prio=29 target_cpu=001")
        ev(lines, t + 0.00005, 1, "bash", 901, "sched_switch",
           "prev_comm=bash prev_pid=901 prev_prio=120 prev_state=R ==> next_comm=gustguard-indi next_pid=600 next_prio=29")
        commands[seq] = int((t + 0.00007) * 1e9) + OFF
        ev(lines, t + 0.00008, 1, "gustguard-indi", 600, "sched_switch",
           "prev_comm=gustguard-indi prev_pid=600 prev_prio=29 prev_state=S ==> next_comm=bash next_pid=901 next_prio=120")
        ev(lines, t + 0.0001, 0, "gustguard-plant", 500, "sched_switch",
           "prev_comm=gustguard-plant prev_pid=500 prev_prio=19 prev_state=S ==> next_comm=bash next_pid=900 next_prio=120")
        if seq != 50 and seq != 120:
            ev(lines, t + 0.0005, 0, "bash", 900, "local_timer_entry", "vector=236")
        if seq % 10 == 0:
            tick = seq // 10
            ts = (states[seq] - OFF) / 1e9
            delay = {14: 0.003, 15: 0.0099}.get(tick, 0.007)
            if tick == 15:
                # The solver (pid 700) is woken on cpu1 and waits 8.1 ms behind tokio-rt-worker.
                ev(lines, ts + 0.0002, 1, "gustguard-plant", 500, "sched_wakeup",
                   "comm=gustguard-nmpc pid=700 prio=120 target_cpu=001")
                for k in range(8):
                    ev(lines, ts + 0.00025 + 0.001 * k, 1, "bash", 901, "sched_switch",
                       "prev_comm=bash prev_pid=901 prev_prio=120 prev_state=R ==> next_comm=tokio-rt-worker next_pid=341 next_prio=110")
                start = ts + 0.0083
            else:
                ev(lines, ts + 0.0002, 1, "gustguard-plant", 500, "sched_wakeup",
                   "comm=gustguard-nmpc pid=700 prio=120 target_cpu=001")
                start = ts + 0.0003
            ev(lines, start, 1, "bash", 901, "sched_switch",
               "prev_comm=bash prev_pid=901 prev_prio=120 prev_state=R ==> next_comm=gustguard-nmpc next_pid=700 next_prio=120")
            ev(lines, start + 0.0015, 1, "gustguard-nmpc", 700, "sched_switch",
               "prev_comm=gustguard-nmpc prev_pid=700 prev_prio=120 prev_state=S ==> next_comm=bash next_pid=901 next_prio=120")
            plans.append((tick, seq, int((ts + delay) * 1e9) + OFF, 1.5))
        t += 0.001
    lines.sort()
    with open(os.path.join(d, "trace.txt"), "w") as f:
        f.write("# tracer: nop\n#\n")
        for _, line in lines:
            f.write(line + "\n")
    with open(os.path.join(d, "offset_ns"), "w") as f:
        f.write("%d\n%d\n" % (OFF, OFF))
    os.makedirs(os.path.join(d, "run"))
    db = sqlite3.connect(os.path.join(d, "run", "log.db"))
    db.execute("create table state (seq integer, publish_ns integer)")
    db.execute("create table command (seq integer, publish_ns integer)")
    db.execute("create table plan (tick integer, seq integer, publish_ns integer, solve_ms real)")
    db.executemany("insert into state values (?, ?)", states.items())
    db.executemany("insert into command values (?, ?)", commands.items())
    db.executemany("insert into plan values (?, ?, ?, ?)", plans)
    db.commit()


def main():
    failures = []
    with tempfile.TemporaryDirectory() as d:
        build(d)
        r = subprocess.run([sys.executable, os.path.join(HERE, "trace_report.py"), d],
                           capture_output=True, text=True)
        out = r.stdout
        print(out)
        if r.returncode != 0:
            failures.append("trace_report.py exited %d: %s" % (r.returncode, r.stderr))
        checks = [
            ("plant periods late (state gap > 1.5 ms): 2; with the plant's CPU silent for most "
             "of the delay (vCPU not running): 1", "two late periods, one of them a silent CPU"),
            ("state 120: gap 4.00 ms, cpu0 silent", "the busy one is named"),
            ("(inside the guest)", "... and called the guest's"),
            ("indi hop, 200 of 200 ticks", "every hop cut in three"),
            ("plant write -> wake-up   median 0.030", "write part: 30 us"),
            ("wake-up -> running       median 0.010", "wake-up part: 10 us"),
            ("woken on another CPU than the plant's: ", "remote wake-ups counted"),
            ("plan gaps beyond 15.0 ms (1.5 x the median gap): 1", "one late plan"),
            ("plan 15: published 9.9 ms after its state", "its delay"),
            ("the solver ran 1.5 ms, was runnable but not running 8.1 ms, asleep 0.3 ms", "its time"),
            ("waited 8.1 ms on cpu1", "where it waited"),
            ("tokio-rt-worker x8", "behind whom"),
        ]
        for needle, what in checks:
            if needle not in out:
                failures.append("%s: expected '%s'" % (what, needle))
        # Bad input: a directory without the trace names what is missing.
        with tempfile.TemporaryDirectory() as e:
            r = subprocess.run([sys.executable, os.path.join(HERE, "trace_report.py"), e],
                               capture_output=True, text=True)
            if r.returncode == 0 or "trace.txt: missing" not in r.stderr:
                failures.append("an empty directory: expected a non-zero exit naming trace.txt, got %d %r"
                                % (r.returncode, r.stderr))
    for f in failures:
        print("FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
