#!/usr/bin/env python3
"""Where a traced realtime run lost its time: tests/system/trace_report.py OUT_DIR

OUT_DIR is what tests/system/trace_realtime.sh wrote: trace.txt (ftrace, CLOCK_MONOTONIC),
offset_ns (CLOCK_REALTIME - CLOCK_MONOTONIC, before and after the run) and run/ (the run
directory, whose log.db holds every sample's publish stamp, CLOCK_REALTIME).

1. Late plant periods (a state more than 1.5 ms after the one before): was the CPU the plant's
   timer woke it on silent (not one trace event: no timer tick, no interrupt, no switch) for most
   of the delay? A CPU that records nothing while a timer is due is not running: the hypervisor
   has descheduled the vCPU. Otherwise the delay happened inside the guest.
2. The indi hop of every tick (state publish -> command publish) in three parts: the plant's
   write until it wakes indi's receive thread; that thread's wait to run (on another CPU: an
   inter-processor interrupt); indi's own work until it stamps the command.
3. Late plans (a gap between two plan publications beyond the deadline): what the NMPC worker's
   solving thread did between its state's publication and the plan's: running, runnable but not
   running (and who ran on that CPU instead), or asleep (the publish phase).
"""
import bisect
import collections
import os
import re
import sqlite3
import statistics
import sys

LINE = re.compile(r"^\s*(.+?)-(\d+)\s+(?:\(\s*[\d-]+\)\s+)?\[(\d+)\]\s+(\S+)\s+([\d.]+):\s+(\w+):(.*)$")
WAKE = re.compile(r"comm=(.*?) pid=(\d+) prio=(\d+) target_cpu=(\d+)")
SWITCH = re.compile(r"prev_comm=(.*?) prev_pid=(\d+) prev_prio=\d+ prev_state=(\S+) ==> "
                    r"next_comm=(.*?) next_pid=(\d+)")


def fail(msg):
    sys.exit("trace_report.py: " + msg)


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))]


def main():
    if len(sys.argv) != 2:
        fail("usage: trace_report.py OUT_DIR (written by trace_realtime.sh)")
    d = sys.argv[1]
    for f in ("trace.txt", "offset_ns", "run/log.db"):
        if not os.path.exists(os.path.join(d, f)):
            fail(f"{os.path.join(d, f)}: missing (expected trace_realtime.sh's output)")
    offs = [int(x) for x in open(os.path.join(d, "offset_ns")).read().split()]
    off = sum(offs) / len(offs)
    db = sqlite3.connect(os.path.join(d, "run/log.db"))
    state = dict(db.execute("select seq, publish_ns from state"))
    command = dict(db.execute("select seq, publish_ns from command"))
    plans = db.execute("select tick, seq, publish_ns, solve_ms from plan order by tick").fetchall()
    if not state:
        fail(f"{d}/run/log.db: no state samples")
    mono = lambda ns: (ns - off) / 1e9
    t0, t1 = mono(min(state.values())), mono(max(state.values()))

    # One pass over the trace: per-CPU event times, wake-ups, switches.
    cpu_ev = collections.defaultdict(list)
    wakes = []        # (t, waker comm, woken pid, woken comm, target cpu, cpu, hardirq)
    switches = []     # (t, cpu, prev pid, prev state, next pid, next comm)
    comm_of = {}
    for line in open(os.path.join(d, "trace.txt"), errors="replace"):
        m = LINE.match(line)
        if not m:
            continue
        comm, pid, cpu, flags, ts, ev, rest = m.groups()
        t = float(ts)
        if t < t0 - 0.05 or t > t1 + 0.05:
            continue
        cpu = int(cpu)
        cpu_ev[cpu].append(t)
        if ev == "sched_wakeup":
            w = WAKE.search(rest)
            if w:
                wakes.append((t, comm, int(w.group(2)), w.group(1), int(w.group(4)), cpu, "h" in flags))
                comm_of[int(w.group(2))] = w.group(1)
        elif ev == "sched_switch":
            s = SWITCH.search(rest)
            if s:
                switches.append((t, cpu, int(s.group(2)), s.group(3), int(s.group(5)), s.group(4)))
                comm_of[int(s.group(2))] = s.group(1)
                comm_of[int(s.group(5))] = s.group(4)
    if not switches:
        fail(f"{d}/trace.txt: no scheduler events inside the run's window (was the trace on?)")

    def silence(cpu, a, b):
        e = cpu_ev.get(cpu, [])
        i, j = bisect.bisect_left(e, a), bisect.bisect_right(e, b)
        pts = [a] + e[i:j] + [b]
        return max(y - x for x, y in zip(pts, pts[1:]))

    print(f"run {d}/run: {t1 - t0:.1f} s of states, {len(state)} states, trace "
          f"{sum(len(v) for v in cpu_ev.values())} events on {len(cpu_ev)} CPUs")

    # 1. Late plant periods.
    timer_wakes = collections.Counter(w[2] for w in wakes if w[6] and w[3] == "gustguard-plant")
    plant_main = timer_wakes.most_common(1)[0][0] if timer_wakes else None
    pw = [(w[0], w[5]) for w in wakes if w[2] == plant_main and w[6]]
    pwt = [x[0] for x in pw]
    seqs = sorted(state)
    late = host = 0
    worst = []
    for a, b in zip(seqs, seqs[1:]):
        gap = (state[b] - state[a]) / 1e6
        if gap <= 1.5:
            continue
        late += 1
        due, at = mono(state[a]) + 0.001, mono(state[b])
        i = bisect.bisect_right(pwt, at) - 1
        cpu = pw[i][1] if i >= 0 else 0
        s = silence(cpu, due, at) * 1e3
        is_host = s >= 0.7 * (gap - 1.0)
        host += is_host
        worst.append((gap, b, cpu, s, is_host))
    print(f"\n1. plant periods late (state gap > 1.5 ms): {late}; with the plant's CPU silent for "
          f"most of the delay (vCPU not running): {host}")
    for gap, b, cpu, s, is_host in sorted(worst, reverse=True)[:5]:
        print(f"   state {b}: gap {gap:.2f} ms, cpu{cpu} silent {s:.2f} ms"
              f"{'' if is_host else '  (inside the guest)'}")

    # 2. The indi hop.
    iw = [w for w in wakes if w[1].startswith("gustguard-plan") and w[3] == "gustguard-indi"]
    iwt = [w[0] for w in iw]
    sw_in = collections.defaultdict(list)
    for t, cpu, _, _, nxt, _ in switches:
        sw_in[nxt].append(t)
    rows = []
    for seq, p in state.items():
        if seq not in command:
            continue
        a, b = mono(p), mono(command[seq])
        i = bisect.bisect_left(iwt, a)
        if i >= len(iw) or iw[i][0] > b:
            continue
        tw, _, pid, _, tcpu, wcpu, _ = iw[i]
        s = sw_in.get(pid, [])
        j = bisect.bisect_left(s, tw)
        if j >= len(s) or s[j] > b:
            continue
        rows.append(((b - a) * 1e3, (tw - a) * 1e3, (s[j] - tw) * 1e3, (b - s[j]) * 1e3, tcpu != wcpu))
    print(f"\n2. indi hop, {len(rows)} of {len(command)} ticks cut in three (ms):")
    if rows:
        for name, k in (("hop", 0), ("plant write -> wake-up", 1), ("wake-up -> running", 2),
                        ("indi -> command", 3)):
            v = [r[k] for r in rows]
            print(f"   {name:24s} median {quantile(v, .5):.3f}  p90 {quantile(v, .9):.3f}  "
                  f"p99 {quantile(v, .99):.3f}  max {max(v):.3f}")
        thr = quantile([r[0] for r in rows], .99)
        tail = [r for r in rows if r[0] >= thr]
        big = collections.Counter(max(((1, "write"), (2, "wake-up"), (3, "indi")),
                                      key=lambda x: r[x[0]])[1] for r in tail)
        print(f"   the tail (hop >= p99, {len(tail)} ticks): mean write {statistics.mean(r[1] for r in tail):.3f}, "
              f"wake-up {statistics.mean(r[2] for r in tail):.3f}, indi {statistics.mean(r[3] for r in tail):.3f}; "
              f"largest part: {dict(big)}; woken on another CPU than the plant's: "
              f"{sum(r[4] for r in tail)} of {len(tail)}")

    # 3. Late plans.
    gaps = [(b[2] - a[2]) / 1e6 for a, b in zip(plans, plans[1:])]
    deadline = 1.5 * statistics.median(gaps) if gaps else 0
    nm = [pid for pid, c in comm_of.items() if c == "gustguard-nmpc"]
    # The solving thread: the worker's thread with the most running time.
    run_time, last_in = collections.Counter(), {}
    for t, cpu, prev, _, nxt, _ in switches:
        if prev in last_in:
            run_time[prev] += t - last_in.pop(prev)
        if nxt in nm:
            last_in[nxt] = t
    solver = max(nm, key=lambda p: run_time[p]) if nm else None
    late_plans = [(a, b) for (a, b), g in zip(zip(plans, plans[1:]), gaps) if g > deadline]
    print(f"\n3. plan gaps beyond {deadline:.1f} ms (1.5 x the median gap): {len(late_plans)}")
    for a, b in late_plans:
        tick, seq, pub, solve_ms = b
        if seq not in state or solver is None:
            continue
        ta, tb = mono(state[seq]), mono(pub)
        prev_gap = (state[seq] - state.get(a[1], state[seq])) / 1e6
        ev = [(t, "in", cpu) for t, cpu, _, _, nxt, _ in switches if nxt == solver and ta <= t <= tb]
        ev += [(t, "preempted" if st.startswith("R") else "sleeps", cpu)
               for t, cpu, prev, st, _, _ in switches if prev == solver and ta <= t <= tb]
        ev += [(w[0], "woken", w[4]) for w in wakes if w[2] == solver and ta <= w[0] <= tb]
        ev.sort()
        # Intervals of the solver's state; it is asleep at the state's publication (normally).
        spans, mode, since, where = [], "asleep", ta, None
        for t, kind, cpu in ev + [(tb, "end", None)]:
            spans.append((since, t, mode, where))
            if kind == "in":
                mode, where = "running", cpu
            elif kind in ("preempted", "woken"):
                mode, where = "runnable", cpu
            elif kind == "sleeps":
                mode = "asleep"
            since = t
        total = lambda m: sum(e - s for s, e, mm, _ in spans if mm == m) * 1e3
        detail = []
        for s0, s1, mm, cpu in spans:
            if mm != "runnable" or s1 - s0 < 0.0005 or cpu is None:
                continue
            # What ran there: the task current when the wait began, and each switched in during it.
            on_cpu = [(t, nxt, nc) for t, c, _, _, nxt, nc in switches if c == cpu]
            before = [x for x in on_cpu if x[0] < s0]
            ran = collections.Counter(nc for t, nxt, nc in (before[-1:] + [x for x in on_cpu if s0 <= x[0] <= s1])
                                      if nxt != solver)
            detail.append(f"waited {(s1 - s0) * 1e3:.1f} ms on cpu{cpu} (silent at most "
                          f"{silence(cpu, s0, s1) * 1e3:.1f} ms; ran there: "
                          + ", ".join(f"{c} x{n}" for c, n in ran.most_common(3)) + ")")
        print(f"   plan {tick}: published {(tb - ta) * 1e3:.1f} ms after its state (the state "
              f"{prev_gap:.1f} ms after the one before), solve {solve_ms:.1f} ms; the solver ran "
              f"{total('running'):.1f} ms, was runnable but not running {total('runnable'):.1f} ms, "
              f"asleep {total('asleep'):.1f} ms")
        for x in detail:
            print("     " + x)


if __name__ == "__main__":
    main()
