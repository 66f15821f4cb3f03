#!/usr/bin/env bash
# The latency experiment (docs/latency.md): realtime runs with the NMPC worker in a network
# namespace of its own and gustguard-linkem on the veth to it, one run per one-way delay, per
# scheme and per latency-compensation setting.
#
#   deploy/experiments/latency.sh --duration-s S --out DIR [--delays-ms 0,1,2,5,10,20,50]
#       [--jitter-ms J] [--loss-pct P] [--seed N] [--schemes indi_robust_nmpc_online,nmpc]
#       [--compensation true,false] [--bin DIR] [-- LAUNCH_OPTIONS...]
#
# Runs from a checkout (deploy/experiments/latency.sh, programs in build/bin) or from an installed
# prefix (P/share/gustguard/experiments/latency.sh, programs in P/bin); --bin DIR (or
# GUSTGUARD_BIN) for others. Its scenarios, launch.sh and helpers are those beside it
# (../scenarios, ../launch.sh).
# Schemes are the scenarios scenarios/indi_robust_nmpc_online_g4.yaml (INDI-coupled robust
# NMPC, online bound) and nmpc_100hz_g4.yaml (nominal NMPC), run for S seconds; each run's
# scenario is that file with duration_s and realtime.latency_compensation set, nothing else. The
# delay is added to both directions (the round trip grows by 2 d), with J ms of jitter and P % of
# loss, seeded by N. Options after -- go to launch.sh (e.g. --keep-awake).
# Writes DIR/runs/<scheme>-comp<true|false>-d<delay>/ (each a launch.sh run directory, plus
# linkem-stats.json and run.json), DIR/scenarios/, DIR/latency.csv (a row per run), DIR/latency.png
# and DIR/report.md (experiments/latency_report.py), and DIR/experiment.json (command, date,
# the programs' version as their manifests give it, load average before and after). Needs root
# (network namespaces). The namespaces, the emulator and every service go when it ends, however
# it ends. Exit 0 when every run completed, 1 when some did not (their rows say so), 2 on bad
# options.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (a failed run is reported instead).
trap 'failed_cmd="$BASH_COMMAND (line $LINENO)"' ERR
here=$(cd "$(dirname "$0")" && pwd)
# deploy/ of a checkout or P/share/gustguard of an installed prefix: launch.sh and its data.
deploy=$(cd "$here/.." && pwd)
if [ "$(basename "$deploy")" = gustguard ] && [ "$(basename "$(dirname "$deploy")")" = share ]; then
  default_bin=$(cd "$deploy/../.." && pwd)/bin
else
  default_bin=$(cd "$deploy/.." && pwd)/build/bin
fi
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
die() { echo "latency.sh: $*" >&2; exit 2; }

delays=0,1,2,5,10,20,50 jitter=0 loss=0 seed=1 duration="" out=""
schemes=indi_robust_nmpc_online,nmpc compensation=true,false
bin="${GUSTGUARD_BIN:-$default_bin}"
launch_extra=()
cmdline="$0 $*"
while [ $# -gt 0 ]; do
  case "$1" in
    --delays-ms) delays=${2:-}; shift 2 ;;
    --jitter-ms) jitter=${2:-}; shift 2 ;;
    --loss-pct) loss=${2:-}; shift 2 ;;
    --seed) seed=${2:-}; shift 2 ;;
    --duration-s) duration=${2:-}; shift 2 ;;
    --out) out=${2:-}; shift 2 ;;
    --schemes) schemes=${2:-}; shift 2 ;;
    --compensation) compensation=${2:-}; shift 2 ;;
    --bin) bin=${2:-}; shift 2 ;;
    --) shift; launch_extra=("$@"); break ;;
    -h|--help) usage ;;
    *) echo "latency.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[ -n "$duration" ] && [ -n "$out" ] || usage
number() { [[ $2 =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "$1 '$2': expected a non-negative number"; }
number --duration-s "$duration"
number --jitter-ms "$jitter"
number --loss-pct "$loss"
[[ $seed =~ ^[0-9]+$ ]] || die "--seed '$seed': expected a whole number"
IFS=, read -r -a delay_list <<< "$delays"
[ ${#delay_list[@]} -gt 0 ] || die "--delays-ms: expected a list, e.g. 0,1,2,5"
for d in "${delay_list[@]}"; do number "--delays-ms (item)" "$d"; done
declare -A base_of=([indi_robust_nmpc_online]=indi_robust_nmpc_online_g4 [nmpc]=nmpc_100hz_g4)
IFS=, read -r -a scheme_list <<< "$schemes"
for s in "${scheme_list[@]}"; do
  [ -n "${base_of[$s]:-}" ] || die "--schemes $s: expected indi_robust_nmpc_online or nmpc"
done
IFS=, read -r -a comp_list <<< "$compensation"
for c in "${comp_list[@]}"; do
  case "$c" in true|false) ;; *) die "--compensation $c: expected true or false" ;; esac
done
for exe in gustguard-linkem gustguard-sim gustguard-plant gustguard-indi gustguard-nmpc gustguard-bound gustguard-logger; do
  [ -x "$bin/$exe" ] || die "no executable $bin/$exe (build first, or --bin DIR)"
done
[ "$(id -u)" = 0 ] || die "needs root (network namespaces, ip netns exec)"

mkdir -p "$out/runs" "$out/scenarios" || exit 2
out=$(cd "$out" && pwd)

# realtime.latency_compensation: when this build does not know the key yet, a scenario with it is
# refused; the runs then go without it, and both arms are the same controller (run.json and the
# report say so).
probe=$out/scenarios/probe-compensation.yaml
grep -v '^duration_s:' "$deploy/scenarios/nmpc_100hz_g4.yaml" > "$probe"
printf 'duration_s: 0.02\nrealtime:\n  latency_compensation: false\n' >> "$probe"
if probe_out=$("$bin/gustguard-sim" --log-level error --scenario "$probe" --out "$out/scenarios/probe-run" 2>&1); then
  comp_key=set
elif [[ $probe_out == *latency_compensation* ]]; then
  comp_key=unsupported
  echo "latency.sh: this build does not know realtime.latency_compensation; the runs go without it (both arms equal)" >&2
else
  echo "latency.sh: gustguard-sim failed on $probe:" >&2; echo "$probe_out" >&2; exit 1
fi
# The version of the programs run (their manifest's), not of whatever checkout is about.
version=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("version", "unknown"))' \
  "$out/scenarios/probe-run/manifest.json" 2>/dev/null || echo unknown)
rm -rf "$out/scenarios/probe-run" "$probe"

pair=$deploy/netem/netns-pair.sh
prefix=gg-lat-
"$pair" reap $prefix
ns_a=$prefix$$-a ns_b=$prefix$$-b
em_pid="" launch_pid=""
cleanup() {
  local code=$?
  if [ -n "$launch_pid" ]; then kill -TERM "$launch_pid" 2>/dev/null || true; wait "$launch_pid" 2>/dev/null || true; fi
  if [ -n "$em_pid" ]; then kill -TERM "$em_pid" 2>/dev/null || true; wait "$em_pid" 2>/dev/null || true; fi
  "$pair" down "$ns_b" "$ns_a" || true
  if [ $code != 0 ] && [ -n "${failed_cmd:-}" ]; then echo "latency.sh: failed: $failed_cmd" >&2; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
read -r dev_a dev_b < <("$pair" up "$ns_a" "$ns_b") || true
[ -n "${dev_a:-}" ] || { echo "latency.sh: could not make the namespaces" >&2; exit 1; }
"$deploy/qos/make-multihost.sh" --self 198.51.100.1 --peer 198.51.100.2 > "$out/scenarios/host-a.xml" || exit 1
"$deploy/qos/make-multihost.sh" --self 198.51.100.2 --peer 198.51.100.1 > "$out/scenarios/host-b.xml" || exit 1

python3 - "$out/experiment.json" "$cmdline" "$version" \
  "$(cut -d' ' -f1-3 /proc/loadavg)" "$(nproc)" "$comp_key" "$jitter" "$loss" "$seed" "$duration" <<'EOF'
import json, sys, datetime
f, cmd, commit, load, cpus, key, jitter, loss, seed, duration = sys.argv[1:]
json.dump({"command": cmd, "commit": commit, "started_utc": datetime.datetime.utcnow().isoformat() + "Z",
           "loadavg_before": load, "cpus": int(cpus), "compensation_key": key,
           "jitter_ms": float(jitter), "loss_pct": float(loss), "seed": int(seed),
           "duration_s": float(duration)}, open(f, "w"), indent=2)
EOF

failed=0
for scheme in "${scheme_list[@]}"; do
  for comp in "${comp_list[@]}"; do
    for d in "${delay_list[@]}"; do
      name=$scheme-comp$comp-d$d
      run_dir=$out/runs/$name
      rm -rf "$run_dir"; mkdir -p "$run_dir"
      scenario=$out/scenarios/$name.yaml
      base=$deploy/scenarios/${base_of[$scheme]}.yaml
      grep -q '^realtime:' "$base" && die "$base has a realtime section; this script writes its own"
      { grep -v '^duration_s:' "$base"; echo "duration_s: $duration"
        if [ $comp_key = set ]; then printf 'realtime:\n  latency_compensation: %s\n' "$comp"; fi; } > "$scenario"
      echo "latency.sh: $name: ${duration} s realtime, one-way delay $d ms (jitter $jitter ms, loss $loss %)"
      rm -f "$run_dir/linkem.ready"
      "$bin/gustguard-linkem" --netns "$ns_a" --dev "$dev_a" --delay-ms "$d" --jitter-ms "$jitter" \
        --loss-pct "$loss" --seed "$seed" --rt-priority 90 --stats "$run_dir/linkem-stats.json" \
        --ready-file "$run_dir/linkem.ready" > "$run_dir/linkem.log" 2>&1 &
      em_pid=$!
      for _ in $(seq 200); do [ -e "$run_dir/linkem.ready" ] && break; kill -0 $em_pid 2>/dev/null || break; sleep 0.05; done
      if [ ! -e "$run_dir/linkem.ready" ]; then
        echo "latency.sh: the emulator did not start:" >&2; cat "$run_dir/linkem.log" >&2; exit 1
      fi
      started=$(date -u +%FT%TZ) load_before=$(cut -d' ' -f1-3 /proc/loadavg)
      ip netns exec "$ns_a" env FASTRTPS_DEFAULT_PROFILES_FILE="$out/scenarios/host-a.xml" \
        "$deploy/launch.sh" --scenario "$scenario" --out "$run_dir" --clock realtime --bin "$bin" \
        --qos-of "nmpc=$out/scenarios/host-b.xml" --netns-of "nmpc=$ns_b" "${launch_extra[@]}" \
        > "$run_dir/launch.log" 2>&1 &
      launch_pid=$!
      rc=0; wait $launch_pid || rc=$?; launch_pid=""
      kill -TERM $em_pid 2>/dev/null || true; wait $em_pid || true; em_pid=""
      [ $rc = 0 ] || { failed=1; echo "latency.sh: $name: launch.sh exit $rc (see $run_dir/launch.log)" >&2; }
      python3 - "$run_dir/run.json" "$scheme" "$d" "$comp" "$comp_key" "$jitter" "$loss" "$rc" \
        "$started" "$load_before" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'EOF'
import json, sys
f, scheme, d, comp, key, jitter, loss, rc, started, lb, la = sys.argv[1:]
json.dump({"scheme": scheme, "delay_ms": float(d), "compensation": comp == "true",
           "compensation_key": key, "jitter_ms": float(jitter), "loss_pct": float(loss),
           "launch_rc": int(rc), "started_utc": started, "loadavg_before": lb, "loadavg_after": la},
          open(f, "w"), indent=2)
EOF
    done
  done
done

python3 - "$out/experiment.json" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'EOF'
import json, sys, datetime
j = json.load(open(sys.argv[1]))
j["loadavg_after"] = sys.argv[2]
j["finished_utc"] = datetime.datetime.utcnow().isoformat() + "Z"
json.dump(j, open(sys.argv[1], "w"), indent=2)
EOF
"$here/latency_report.py" "$out" || exit 1  # its shebang: the Debian python3 with matplotlib
echo "latency.sh: $out/latency.csv, $out/latency.png, $out/report.md"
exit $failed
