#!/usr/bin/env bash
# docs/results.md's tables from the study suites: reruns the suites (--run) or takes the output
# directories already in RUNS_DIR, and rewrites every block of results.md marked
# <!-- report:SUITE[#HEADING] begin --> ... <!-- report:SUITE[#HEADING] end --> with the suite's
# report.md (deploy/experiments/update_results.py). A change of the code that moves a figure then
# shows in `git diff docs/results.md`.
#
#   deploy/experiments/update-results.sh [--run] [--runs DIR]
#       [--suites paper,authority,gustmap,bounds,robustness,flowspeed,recovery,preview]
#       [--workers N] [--bin DIR] [--results FILE]
#
# From a checkout (programs in build/bin, RESULTS docs/results.md, RUNS_DIR runs/ of the
# checkout) or from an installed prefix (P/share/gustguard/experiments/update-results.sh:
# programs in P/bin, RUNS_DIR ./runs, --results FILE required: a prefix holds no docs); --bin DIR
# (or GUSTGUARD_BIN) for other programs.
# --runs: where the suites' directories are (RUNS_DIR/<suite>/report.md). --run:
# run `gustguard-sim --suite S --out RUNS_DIR/S` for each suite first (paper about 20 s, authority
# about 1 min, gustmap about 2 min, bounds about 2 min on 2 cores; robustness 76 min, flowspeed
# 1.3 min, recovery 9 min and preview 4.5 min as measured on 2 shared cores under a load average of 3-38, the
# robustness study about 20 min alone by its runs' CPU time). Exit 1 when a suite failed or a
# block found no report (that block is left unchanged), 2 on bad options.
set -euo pipefail
# A command that fails unexpectedly is named on the way out (a failed suite is reported instead).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'code=$?; if [ $code != 0 ] && [ -n "${failed:-}" ]; then echo "update-results.sh: failed: $failed" >&2; fi' EXIT
here=$(cd "$(dirname "$0")" && pwd)
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
# deploy/ of a checkout, or P/share/gustguard of an installed prefix.
deploy=$(cd "$here/.." && pwd)
if [ "$(basename "$deploy")" = gustguard ] && [ "$(basename "$(dirname "$deploy")")" = share ]; then
  bin=$(cd "$deploy/../.." && pwd)/bin runs=$PWD/runs results=""
else
  root=$(cd "$deploy/.." && pwd)
  bin=$root/build/bin runs=$root/runs results=$root/docs/results.md
fi
bin=${GUSTGUARD_BIN:-$bin}
run=0 suites=paper,authority,gustmap,bounds,robustness,flowspeed,recovery,preview workers=""
while [ $# -gt 0 ]; do
  case "$1" in
    --run) run=1; shift ;;
    --runs) runs=${2:-}; shift 2 ;;
    --suites) suites=${2:-}; shift 2 ;;
    --workers) workers=${2:-}; shift 2 ;;
    --bin) bin=${2:-}; shift 2 ;;
    --results) results=${2:-}; shift 2 ;;
    -h|--help) usage ;;
    *) echo "update-results.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[ -n "$results" ] || { echo "update-results.sh: --results FILE is required (an installed prefix has no docs/results.md)" >&2; exit 2; }
[ -f "$results" ] || { echo "update-results.sh: --results $results: no such file" >&2; exit 2; }
rc=0
if [ $run = 1 ]; then
  [ -x "$bin/gustguard-sim" ] || { echo "update-results.sh: no $bin/gustguard-sim (build first, or --bin DIR)" >&2; exit 2; }
  IFS=, read -r -a list <<< "$suites"
  for s in "${list[@]}"; do
    echo "update-results.sh: gustguard-sim --suite $s --out $runs/$s" >&2
    "$bin/gustguard-sim" --suite "$s" --out "$runs/$s" --log-level warn ${workers:+--workers "$workers"} ||
      { echo "update-results.sh: suite $s failed" >&2; rc=1; }
  done
fi
python3 "$here/update_results.py" "$results" "$runs" || rc=1
exit $rc
