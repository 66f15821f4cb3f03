#!/usr/bin/env bash
# A study suite split into shards that GNU parallel runs, here or on other hosts, then merged
# into the summary, report and figures a single run writes (docs/results.md, "Studies on more
# than one machine").
#
#   deploy/experiments/study-parallel.sh --out DIR [--suite robustness] [--shards N] [--jobs J]
#       [--sshlogin LOGINS] [--bin DIR] [-- ARGS for gustguard-sim]
#
# --shards: how many shares (default 2 x the jobs); --jobs: shards at once on each host (default
# the cores here); --sshlogin: GNU parallel's list of hosts ("4/alice@hostb,:" runs up to 4 on
# hostb and the default number here). A remote host needs gustguard installed (the package) and
# finds gustguard-sim on its PATH; each shard writes DIR/shard-I/ in its working directory there
# and GNU parallel brings partial.json back. ARGS go to every shard (e.g. --study FILE --quick:
# a study file must be at the same path on every host). Progress and the time left: GNU
# parallel's --eta. Exit 1 when a shard or the merge failed, 2 on bad options.
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'code=$?; if [ $code != 0 ] && [ -n "${failed:-}" ]; then echo "study-parallel.sh: failed: $failed" >&2; fi' EXIT
here=$(cd "$(dirname "$0")" && pwd)
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
out="" suite=robustness shards="" jobs=$(nproc) sshlogin="" bin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=${2:-}; shift 2 ;;
    --suite) suite=${2:-}; shift 2 ;;
    --shards) shards=${2:-}; shift 2 ;;
    --jobs) jobs=${2:-}; shift 2 ;;
    --sshlogin) sshlogin=${2:-}; shift 2 ;;
    --bin) bin=${2:-}; shift 2 ;;
    --) shift; break ;;
    -h|--help) usage ;;
    *) echo "study-parallel.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[ -n "$out" ] || { echo "study-parallel.sh: --out DIR is required" >&2; usage; }
command -v parallel >/dev/null || { echo "study-parallel.sh: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "study-parallel.sh: --jobs '$jobs': expected a whole number >= 1" >&2; exit 2; }
[ -n "$shards" ] || shards=$((2 * jobs))
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "study-parallel.sh: --shards '$shards': expected a whole number >= 1" >&2; exit 2; }
# gustguard-sim: --bin, else beside an installed share/gustguard (P/share/gustguard/experiments
# -> P/bin), else a checkout's build/bin, else the PATH.
if [ -z "$bin" ]; then
  for b in "$here/../../../bin" "$here/../../build/bin"; do
    if [ -x "$b/gustguard-sim" ]; then bin=$(cd "$b" && pwd); break; fi
  done
fi
sim=gustguard-sim
[ -n "$bin" ] && sim="$bin/gustguard-sim"
if [ -z "$sshlogin" ] && ! command -v "$sim" >/dev/null; then
  echo "study-parallel.sh: no gustguard-sim (build first, or --bin DIR)" >&2; exit 2
fi
# Remote hosts run their own installed gustguard-sim.
[ -n "$sshlogin" ] && sim=gustguard-sim
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$out"
echo "study-parallel.sh: --suite $suite in $shards shards, $jobs at once${sshlogin:+ on $sshlogin}; partial results in $out/shard-*/"
extra=$(printf ' %q' "$@")
par=(parallel --halt soon,fail=1 --jobs "$jobs" --joblog "$out/joblog.txt")
# The time left: GNU parallel's --eta on a terminal; elsewhere (a log, CI) a line per shard done.
[ -t 2 ] && par+=(--eta)
[ -n "$sshlogin" ] && par+=(--sshlogin "$sshlogin" --return 'shard-{}/partial.json' --workdir ...)
rc=0
# Each shard uses one worker process: GNU parallel keeps the cores busy.
start=$(date +%s)
"${par[@]}" "$sim --suite $suite --shard {}/$shards --workers 1 --no-figures --log-level warn --out shard-{}$extra && echo \"study-parallel.sh: shard {}/$shards done, \$((\$(date +%s) - $start)) s since the start\"" ::: $(seq 1 "$shards") || rc=$?
if [ $rc != 0 ]; then
  echo "study-parallel.sh: a shard failed (GNU parallel exit $rc); its log is above" >&2; exit 1
fi
dirs=()
for i in $(seq 1 "$shards"); do dirs+=("$out/shard-$i"); done
local_sim="${bin:+$bin/}gustguard-sim"
"$local_sim" --merge "${dirs[@]}" --log-level warn --out "$out" || { echo "study-parallel.sh: the merge failed" >&2; exit 1; }
echo "study-parallel.sh: wrote $out/summary.json, report.md, manifest.json"
