#!/usr/bin/env bash
# The long fuzz run behind docs/security.md's figures: every target of an existing fuzz build
# (tests/fuzz/ci.sh makes one) for RUNS inputs, each with a corpus of its own under OUT, and a
# Markdown table of cases, time, speed, coverage (libFuzzer's edges and features), corpus size and
# findings (crash/leak/timeout/oom files left in OUT/<target>/artifacts).
#   tests/fuzz/run_long.sh BUILD_DIR OUT_DIR [SAMPLE_RUNS [LOADER_RUNS]]   (default 1e6, 1e5)
# Environment: GG_FUZZ_TARGETS (a space-separated subset, default all), GG_FUZZ_MAX_SECONDS (a
# time limit per target as well, default none).
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "run_long.sh: failed: $failed" >&2; fi' EXIT
if [[ $# -lt 2 ]]; then
  echo "usage: $0 BUILD_DIR OUT_DIR [SAMPLE_RUNS [LOADER_RUNS]]" >&2
  exit 2
fi
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
sample_runs=${3:-1000000}
loader_runs=${4:-100000}
seeds="$root/tests/fuzz/corpus"
declare -A seed_dirs=(
  [state]="$seeds/state" [truth]="$seeds/truth" [plan]="$seeds/plan" [command]="$seeds/command"
  [residue]="$seeds/residue" [bound]="$seeds/bound" [estimate]="$seeds/estimate"
  [status]="$seeds/status"
  [scenario]="$root/deploy/scenarios" [params]="$root/deploy/params" [qos]="$root/deploy/qos")
table="$out/summary.md"
{
  echo "| target | cases | time [s] | cases/s | edges | features | corpus | findings |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$table"
limit=()
[[ -n "${GG_FUZZ_MAX_SECONDS:-}" ]] && limit=(-max_total_time="$GG_FUZZ_MAX_SECONDS")
for t in ${GG_FUZZ_TARGETS:-state truth plan command residue bound estimate status scenario params qos}; do
  exe="$build/bin/fuzz_$t"
  [[ -x "$exe" ]] || { echo "run_long.sh: no $exe (build the fuzz tree first)" >&2; exit 2; }
  runs=$sample_runs
  case $t in scenario|params|qos) runs=$loader_runs ;; esac
  dir="$out/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  echo "run_long.sh: $t, $runs cases"
  start=$(date +%s.%N)
  rc=0
  "$exe" -runs="$runs" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" "${seed_dirs[$t]}" >"$dir/log.txt" 2>&1 || rc=$?
  end=$(date +%s.%N)
  secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.0f", b - a }')
  cases=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log.txt" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log.txt" | tail -1)
  last=$(grep -E '^#[0-9]+' "$dir/log.txt" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last")
  found=$(find "$dir/artifacts" -type f | wc -l)
  [[ $rc -ne 0 && $found -eq 0 ]] && found="exit $rc"
  echo "| $t | ${cases:-?} | $secs | ${speed:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $found |" >>"$table"
done
cat "$table"
