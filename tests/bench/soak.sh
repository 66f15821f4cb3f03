#!/usr/bin/env bash
# Soak: the headline scenario in realtime for DURATION, with every service's memory, open files
# and threads sampled as it runs, and the slope of each reported.
#
#   tests/bench/soak.sh DURATION OUT_DIR [--interval S] [--scenario FILE] [--bin DIR]
#                       [--max-rss-slope MB_PER_H] [--skip-s S] [--until-stopped]
#                       [--gust-every S] [-- LAUNCH_ARGS...]
#
# DURATION: seconds, or with a unit: 90s, 10m, 1h. The scenario (default: the headline,
# deploy/scenarios/indi_robust_nmpc_online_g4.yaml) is copied to OUT_DIR/scenario.yaml with that
# duration_s and run by `deploy/launch.sh --clock realtime --keep-awake --out OUT_DIR/run` (extra
# launch.sh options after --). --until-stopped: the scenario runs with duration_s until_stopped
# and launch.sh is sent SIGTERM once the plant has run DURATION (the run ends at the next tick,
# docs/architecture.md, "Long runs"); --gust-every S: the gust comes again every S seconds (gust.repeat_s), and
# summary.json's windows are S long. Every --interval S (default 5) while the plant runs, each
# service's VmRSS and Threads (/proc/PID/status) and open files (/proc/PID/fd) go into
# OUT_DIR/samples.csv (t_s,service,pid,rss_kb,fds,threads). Then OUT_DIR/soak.json and a table:
# per service the least-squares slope of each after the first --skip-s S (default 60) [MB/h,
# files/h, threads/h] and its range; the run's plan deadline misses, fallback ticks, states
# recorded, log.db size; the hops (state -> command, state -> plan, plan -> command) median, p99
# and max per 10 minutes from log.db. Samples end when the plant does: the logger's end-of-run
# rebuild is not the run.
# Exit: 0; 1 the run failed or a service's RSS slope is above --max-rss-slope; 2 bad arguments.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
die() { echo "soak.sh: $*" >&2; exit 2; }
[ $# -ge 2 ] || die "usage: soak.sh DURATION OUT_DIR [--interval S] [--scenario FILE] [--bin DIR] [--max-rss-slope MB_PER_H] [--skip-s S] [-- LAUNCH_ARGS...]"
duration=$1 out=$2
shift 2
interval=5 scenario="$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" bin="" max_slope=""
skip_s=60 until_stopped=0 gust_every=""
launch_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --interval|--scenario|--bin|--max-rss-slope|--skip-s|--gust-every) [ $# -ge 2 ] || die "$1 needs a value" ;;
  esac
  case "$1" in
    --interval) interval=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --max-rss-slope) max_slope=$2; shift 2 ;;
    --skip-s) skip_s=$2; shift 2 ;;
    --until-stopped) until_stopped=1; shift ;;
    --gust-every) gust_every=$2; shift 2 ;;
    --) shift; launch_args=("$@"); break ;;
    *) die "unknown argument '$1'" ;;
  esac
done
case "$duration" in
  *h) secs=$(python3 -c "print(float('${duration%h}') * 3600)" 2>/dev/null) ;;
  *m) secs=$(python3 -c "print(float('${duration%m}') * 60)" 2>/dev/null) ;;
  *s) secs=$(python3 -c "print(float('${duration%s}'))" 2>/dev/null) ;;
  *) secs=$(python3 -c "print(float('$duration'))" 2>/dev/null) ;;
esac
[ -n "${secs:-}" ] && python3 -c "import sys; sys.exit(0 if 1 <= $secs <= 86400 else 1)" ||
  die "DURATION: seconds 1..86400, or 90s, 10m, 1h; not '$duration'"
[[ $interval =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "--interval takes seconds, not '$interval'"
[[ $skip_s =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "--skip-s takes seconds, not '$skip_s'"
[ -z "$gust_every" ] || [[ $gust_every =~ ^[0-9]+(\.[0-9]+)?$ ]] ||
  die "--gust-every takes seconds, not '$gust_every'"
[ -z "$max_slope" ] || [[ $max_slope =~ ^[0-9]+(\.[0-9]+)?$ ]] ||
  die "--max-rss-slope takes MB per hour, not '$max_slope'"
[ -f "$scenario" ] || die "--scenario $scenario: no such file"
mkdir -p "$out"
out=$(cd "$out" && pwd)
rm -rf "$out/run" "$out/samples.csv" "$out/soak.json"
# The scenario with the soak's duration (every other key as it is).
python3 - "$scenario" "$out/scenario.yaml" "$secs" "$until_stopped" "$gust_every" <<'EOF'
import re, sys
src, dst, secs, until, every = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
text = open(src).read()
line = "duration_s: until_stopped" if until == "1" else "duration_s: %g" % secs
text, n = re.subn(r"(?m)^duration_s:.*$", line, text)
if n == 0:
    text = line + "\n" + text
if every:
    # The gust section, flow style on one line ({...}) or a block of indented keys.
    text, n = re.subn(r"(?m)^gust:\s*\{(.*)\}\s*$",
                      lambda m: "gust: {%s, repeat_s: %s}" % (m.group(1), every), text)
    if n == 0:
        text, n = re.subn(r"(?m)^gust:\s*$", "gust:\n  repeat_s: %s" % every, text)
    if n == 0:
        sys.exit("soak.sh: --gust-every: no gust section in " + src)
open(dst, "w").write(text)
EOF
# log.db stays as it is for the hops below (compressed at the end, its size reported both ways).
args=(--scenario "$out/scenario.yaml" --out "$out/run" --clock realtime --keep-awake --compress no)
if [ -n "$bin" ]; then args+=(--bin "$bin"); fi
args+=("${launch_args[@]}")
echo "soak.sh: deploy/launch.sh ${args[*]} ($secs s), sampling every $interval s into $out/samples.csv" >&2
"$root/deploy/launch.sh" "${args[@]}" > "$out/launch.log" 2>&1 &
launch=$!
# TERM: a background job of a script ignores SIGINT, and launch.sh stops its services on TERM.
stop() { kill -TERM "$launch" 2>/dev/null || true; wait "$launch" 2>/dev/null || true; }
trap 'echo "soak.sh: interrupted" >&2; stop; exit 130' INT TERM

echo "t_s,service,pid,rss_kb,fds,threads" > "$out/samples.csv"
t0=${EPOCHREALTIME/[.,]/}
plant_seen=0
while kill -0 "$launch" 2>/dev/null; do
  now=${EPOCHREALTIME/[.,]/}
  t=$(( (now - t0) / 1000 ))
  ts=$(printf '%d.%03d' $((t / 1000)) $((t % 1000)))
  plant_alive=0
  if [ -f "$out/run/services.txt" ]; then
    # The newest pid of each service (a restarted one has a line per start).
    declare -A pids=()
    while read -r svc p _; do pids[$svc]=$p; done < "$out/run/services.txt"
    for svc in "${!pids[@]}"; do
      p=${pids[$svc]}
      [ -r "/proc/$p/status" ] || continue
      rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$p/status" 2>/dev/null || true)
      thr=$(awk '/^Threads:/ { print $2 }' "/proc/$p/status" 2>/dev/null || true)
      fds=$(ls "/proc/$p/fd" 2>/dev/null | wc -l)
      [ -n "$rss" ] && [ -n "$thr" ] || continue
      if [ "$svc" = plant ]; then plant_alive=1; plant_seen=1; fi
      echo "$ts,$svc,$p,$rss,$fds,$thr" >> "$out/samples.csv"
    done
    unset pids
  fi
  # The run is over when the plant is: what follows is the logger's rebuild of the outputs.
  if [ $plant_seen = 1 ] && [ $plant_alive = 0 ]; then break; fi
  # --until-stopped: DURATION after the plant was first seen, the stop (once).
  if [ $until_stopped = 1 ] && [ $plant_seen = 1 ]; then
    plant_t0=${plant_t0:-$now}
    if [ -z "${stop_sent:-}" ] && [ $(( (now - plant_t0) / 1000000 )) -ge "${secs%.*}" ]; then
      echo "soak.sh: ${secs%.*} s: SIGTERM to launch.sh (the run ends at the plant's next tick)" >&2
      kill -TERM "$launch" 2>/dev/null || true
      stop_sent=1
    fi
  fi
  sleep "$interval"
done
rc=0
wait "$launch" || rc=$?
trap - INT TERM
echo "soak.sh: launch.sh exited $rc (its output: $out/launch.log)" >&2

verdict=0
python3 "$here/soak_report.py" "$out" "$skip_s" "${max_slope:-}" "$rc" "$until_stopped" "$gust_every" ||
  verdict=$?
# The record as a long run keeps it: log.db compressed (zstd -3, as launch.sh --compress).
if [ -f "$out/run/log.db" ] && command -v zstd > /dev/null; then
  zstd -q -3 -T0 --rm -f "$out/run/log.db" -o "$out/run/log.db.zst" &&
    echo "soak.sh: log.db.zst $(stat -c %s "$out/run/log.db.zst") bytes" >&2
fi
exit $verdict
