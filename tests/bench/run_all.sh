#!/usr/bin/env bash
# Every benchmark of the project, one after the other, and one Markdown report of them.
#
#   tests/bench/run_all.sh OUT_DIR [--quick] [--build DIR] [--only LIST]
#
# Steps (docs/benchmarks.md says what each measures):
#   nmpc       build/bin/gustguard-bench-nmpc: 3 runs of the default solver, then a horizon sweep
#              (N = 5, 10, 15, 20, 32) and the disturbance-aware prediction (decay, 0.02 s)
#   dist       tests/system/bench_distributed.sh BUILD 5 60, then BUILD 3 60 1 (--keep-awake)
#   multihost  tests/system/bench_multihost.sh BUILD 5 (root, ip netns, fast-discovery-server)
#   secure     tests/security/bench_secure.sh BUILD 11 default,minimal,none (the governance's
#              levels: what is signed and encrypted, and nothing), then
#              tests/security/bench_crypto.sh BUILD (OpenSSL's cost per message; root and perf)
#   rtt        tests/bench/bench_link_rtt.sh BUILD --delays-ms 0,1,2,5,10,20 --count 500 (root)
#   latency    deploy/experiments/latency.sh --duration-s 60 (every delay, scheme and
#              compensation setting; -- --keep-awake) (root)
#   suites     gustguard-sim --suite paper, --suite gustmap (wall time of the in-process studies)
# --quick: the same steps with short durations and one repetition (a smoke run of a few
# minutes; its figures are not benchmark figures). --only nmpc,dist,...: those steps only.
# A step that cannot run here (no root, no ip netns) is skipped and the report says why.
# Writes OUT_DIR/<step>.json|.txt|.err per step, OUT_DIR/steps.tsv, OUT_DIR/host.json and
# OUT_DIR/report.md: the host's facts, then every figure with its ratio to the baseline of the
# same run (in-process, plain, no delay, ...). Exit 0 when every step that ran succeeded, 1 if one
# failed (the report is written either way), 2 on bad options.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (a failing step is recorded instead,
# and the others still run).
trap 'failed_cmd="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed_cmd:-}" ]; then echo "run_all.sh: failed: $failed_cmd" >&2; fi' EXIT
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }

out="" quick=0 build=$root/build only=nmpc,dist,multihost,secure,rtt,latency,suites
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --build) build=${2:-}; shift 2 ;;
    --only) only=${2:-}; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "run_all.sh: unknown option '$1'" >&2; usage ;;
    *) [ -z "$out" ] || usage; out=$1; shift ;;
  esac
done
[ -n "$out" ] || usage
[ -x "$build/bin/gustguard-sim" ] || { echo "run_all.sh: no $build/bin/gustguard-sim (build first, or --build DIR)" >&2; exit 2; }
build=$(cd "$build" && pwd)
mkdir -p "$out" || exit 2
out=$(cd "$out" && pwd)
bin=$build/bin
export FASTRTPS_DEFAULT_PROFILES_FILE=$root/deploy/qos/loopback.xml

# Host facts, before anything runs.
pkgs=$(dpkg-query -W -f='${Package}\t${Version}\n' fastdds-tools fastddsgen 'libfastrtps*' \
  'libfastcdr*' 'coinor-libipopt*' libeigen3-dev gcc gcc-12 2>/dev/null | awk -F'\t' '$2 != ""' || true)
python3 - "$out/host.json" "$quick" "$root" "$build" "$pkgs" <<'PY'
import json, os, platform, subprocess, sys, datetime
path, quick, root, build, pkgs = sys.argv[1:6]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
def git(*a):
    try:
        return subprocess.run(["git", "-C", root, *a], capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""
json.dump({"started_utc": datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC"),
           "cpu_model": cpu, "cpus": os.cpu_count(), "kernel": platform.release(),
           "loadavg_before": open("/proc/loadavg").read().split()[:3],
           "commit": git("rev-parse", "--short", "HEAD") + ("-dirty" if git("status", "--porcelain", "--untracked-files=no") else ""),
           "quick": quick == "1", "build": build,
           "packages": dict(l.split("\t") for l in pkgs.splitlines() if "\t" in l)},
          open(path, "w"), indent=1)
PY

: > "$out/steps.tsv"
failed=0
wanted() { [[ ",$only," == *",$1,"* ]]; }
# step NAME OUTFILE COMMAND...: runs it, stdout to OUTFILE, stderr to NAME.err, and records it.
step() {
  local name=$1 file=$2; shift 2
  local t0 rc=0
  echo "run_all: $name: $*" >&2
  t0=$(date +%s%N)
  "$@" > "$out/$file" 2>> "$out/$name.err" || rc=$?
  printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$file" "$rc" "$(( ($(date +%s%N) - t0) / 1000000 ))" "$*" >> "$out/steps.tsv"
  [ $rc = 0 ] || { failed=1; echo "run_all: $name failed (exit $rc; see $out/$name.err)" >&2; }
}
skip() { printf '%s\t-\tskipped\t0\t%s\n' "$1" "$2" >> "$out/steps.tsv"; echo "run_all: $1 skipped: $2" >&2; }
netns_ok() {
  [ "$(id -u)" = 0 ] || { echo "needs root"; return 1; }
  ip netns list >/dev/null 2>&1 || { echo "no ip netns here"; return 1; }
}

if wanted nmpc; then
  if [ $quick = 1 ]; then
    step nmpc nmpc-1.json "$bin/gustguard-bench-nmpc" --duration 1
    step nmpc nmpc-h5.json "$bin/gustguard-bench-nmpc" --duration 1 --horizon 5 --no-baseline --no-clock-pass
    step nmpc nmpc-h15.json "$bin/gustguard-bench-nmpc" --duration 1 --horizon 15 --no-baseline --no-clock-pass
  else
    for r in 1 2 3; do step nmpc "nmpc-$r.json" "$bin/gustguard-bench-nmpc"; done
    for n in 15 5 10 20 32; do
      step nmpc "nmpc-h$n.json" "$bin/gustguard-bench-nmpc" --horizon "$n" --no-baseline --no-clock-pass
    done
    step nmpc nmpc-decay.json "$bin/gustguard-bench-nmpc" --disturbance decay --decay-s 0.02 --no-baseline --no-clock-pass
  fi
fi

if wanted dist; then
  if [ $quick = 1 ]; then
    step dist dist.json "$root/tests/system/bench_distributed.sh" "$build" 1 5
    step dist dist-awake.json "$root/tests/system/bench_distributed.sh" "$build" 1 5 1
  else
    step dist dist.json "$root/tests/system/bench_distributed.sh" "$build" 5 60
    step dist dist-awake.json "$root/tests/system/bench_distributed.sh" "$build" 3 60 1
  fi
fi

if wanted multihost; then
  if why=$(netns_ok) && command -v fast-discovery-server >/dev/null; then
    step multihost multihost.json "$root/tests/system/bench_multihost.sh" "$build" $([ $quick = 1 ] && echo 1 || echo 5)
  else
    skip multihost "${why:-no fast-discovery-server (Debian: fastdds-tools)}"
  fi
fi

if wanted secure; then
  step secure secure.json "$root/tests/security/bench_secure.sh" "$build" $([ $quick = 1 ] && echo 1 || echo 11) default,minimal,none
  step secure crypto.json "$root/tests/security/bench_crypto.sh" "$build"
fi

if wanted rtt; then
  if why=$(netns_ok); then
    if [ $quick = 1 ]; then
      step rtt rtt.txt "$root/tests/bench/bench_link_rtt.sh" "$build" --delays-ms 0,5 --count 100 --out "$out/rtt.json"
    else
      step rtt rtt.txt "$root/tests/bench/bench_link_rtt.sh" "$build" --delays-ms 0,1,2,5,10,20 --count 500 --out "$out/rtt.json"
    fi
  else
    skip rtt "$why"
  fi
fi

if wanted latency; then
  if why=$(netns_ok); then
    rm -rf "$out/latency"
    if [ $quick = 1 ]; then
      step latency latency.txt "$root/deploy/experiments/latency.sh" --bin "$bin" --delays-ms 0,5 \
        --duration-s 3 --schemes indi_robust_nmpc_online --out "$out/latency"
    else
      step latency latency.txt "$root/deploy/experiments/latency.sh" --bin "$bin" \
        --delays-ms 0,1,2,5,10,20,50 --duration-s 60 --out "$out/latency" -- --keep-awake
    fi
  else
    skip latency "$why"
  fi
fi

if wanted suites; then
  if [ $quick = 1 ]; then
    step suites suite-paper.txt "$bin/gustguard-sim" --suite paper --quick --no-figures --log-level warn --out "$out/suite-paper"
  else
    step suites suite-paper.txt "$bin/gustguard-sim" --suite paper --no-figures --log-level warn --out "$out/suite-paper"
    step suites suite-gustmap.txt "$bin/gustguard-sim" --suite gustmap --no-figures --log-level warn --out "$out/suite-gustmap"
  fi
fi

python3 "$here/run_all_report.py" "$out" || failed=1
echo "run_all: report: $out/report.md" >&2
exit $failed
