#!/usr/bin/env bash
# A realtime run under the kernel's scheduler trace, and where its late samples lost their time
# (docs/architecture.md, "Where the realtime tail comes from"):
#   tests/system/trace_realtime.sh OUT_DIR [launch.sh options...]
#   e.g. tests/system/trace_realtime.sh /tmp/tr1 --scenario S.yaml --keep-awake --bin build/bin
# Runs `deploy/launch.sh --clock realtime --out OUT_DIR/run ...` with ftrace recording scheduler
# switches and wake-ups, timer interrupts, rescheduling IPIs and hrtimer expiries on every CPU,
# then prints tests/system/trace_report.py's report (also in OUT_DIR/report.txt). The raw trace
# is OUT_DIR/trace.txt (about 3 MB per second of run); --keep-trace=0 removes it afterwards.
# Needs root and tracefs (/sys/kernel/tracing or /sys/kernel/debug/tracing); the trace settings
# are restored at the end, also on error or Ctrl-C.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: trace_realtime.sh OUT_DIR [launch.sh options...]}
shift
keep_trace=1
args=()
for a in "$@"; do
  case $a in
    --keep-trace=*) keep_trace=${a#*=} ;;
    --clock|--out) echo "trace_realtime.sh: $a is set here (realtime, OUT_DIR/run)" >&2; exit 2 ;;
    *) args+=("$a") ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "trace_realtime.sh: needs root (ftrace)" >&2; exit 2; }
T=/sys/kernel/tracing
[ -e $T/trace ] || T=/sys/kernel/debug/tracing
[ -e $T/trace ] || { echo "trace_realtime.sh: no tracefs at /sys/kernel/tracing or /sys/kernel/debug/tracing" >&2; exit 2; }
if [ -e "$out/run" ]; then echo "trace_realtime.sh: $out/run exists; choose a new OUT_DIR" >&2; exit 2; fi
mkdir -p "$out"

events="sched:sched_switch sched:sched_wakeup irq_vectors:local_timer_entry irq_vectors:reschedule_entry timer:hrtimer_expire_entry"
saved_clock=$(sed -n 's/.*\[\(.*\)\].*/\1/p' $T/trace_clock)
saved_size=$(sed 's/ .*//' $T/buffer_size_kb)
saved_tgid=$(cat $T/options/record-tgid)
restore() {
  echo 0 > $T/tracing_on
  echo > $T/set_event
  echo > $T/trace
  echo "$saved_size" > $T/buffer_size_kb
  echo "$saved_clock" > $T/trace_clock
  echo "$saved_tgid" > $T/options/record-tgid
}
trap restore EXIT
trap 'exit 130' INT TERM
echo 0 > $T/tracing_on
echo > $T/trace
echo mono > $T/trace_clock        # CLOCK_MONOTONIC; the samples' stamps are CLOCK_REALTIME
echo 1 > $T/options/record-tgid
echo 262144 > $T/buffer_size_kb   # per CPU: about 4 minutes of a run
echo > $T/set_event
for e in $events; do echo "$e" >> $T/set_event; done
offset() { python3 -c 'import time; print(time.clock_gettime_ns(time.CLOCK_REALTIME) - time.clock_gettime_ns(time.CLOCK_MONOTONIC))'; }
offset > "$out/offset_ns"
echo 1 > $T/tracing_on
rc=0
"$root/deploy/launch.sh" --clock realtime --out "$out/run" "${args[@]}" || rc=$?
echo 0 > $T/tracing_on
offset >> "$out/offset_ns"
lost=$(grep -h '^overrun' $T/per_cpu/cpu*/stats | awk '{s += $2} END {print s + 0}')
cat $T/trace > "$out/trace.txt"
restore
trap - EXIT
[ "$lost" = 0 ] || echo "trace_realtime.sh: the trace buffer overran ($lost events lost): the report is partial" >&2
[ "$rc" = 0 ] || { echo "trace_realtime.sh: launch.sh failed ($rc); the trace is in $out" >&2; exit "$rc"; }
python3 "$root/tests/system/trace_report.py" "$out" | tee "$out/report.txt"
[ "$keep_trace" = 1 ] || rm -f "$out/trace.txt"
