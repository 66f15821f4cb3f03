#!/usr/bin/env bash
# The sanitizer build (docs/architecture.md, "Sanitizer builds"): the project with ASan+UBSan (or
# TSan) in a build tree of its own, and tests run under it. deploy/test.sh builds it while the
# normal tests run (GUSTGUARD_CI_STEP=build, at SCHED_IDLE) and runs it after them with the CI set: the lockstep runs of every scheme, the malformed and hostile
# samples, the bad-input refusals, the run key's and the rules' unit tests - the code on the
# services' receive paths. A sanitizer report ends the process with an error (exit 66 for ASan),
# so a test cannot pass over one.
#   tests/sanitize/ci.sh [CTEST_ARGS...]   (default: -R with the CI set; e.g. -L unit)
# Environment: GUSTGUARD_SANITIZE (address,undefined, the default, or thread),
# GUSTGUARD_SANITIZE_BUILD_DIR (build-asan/ or build-tsan/), GUSTGUARD_JOBS (2),
# GUSTGUARD_CMAKE_ARGS (as deploy/build.sh), GUSTGUARD_CI_STEP (build: only build; test: only run
# what was built; default both).
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "sanitize/ci.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
san="${GUSTGUARD_SANITIZE:-address,undefined}"
case "$san" in
  address,undefined) default_dir=build-asan ;;
  thread) default_dir=build-tsan ;;
  *) echo "sanitize/ci.sh: GUSTGUARD_SANITIZE=$san: expected address,undefined or thread" >&2; exit 2 ;;
esac
build="${GUSTGUARD_SANITIZE_BUILD_DIR:-$root/$default_dir}"
jobs="${GUSTGUARD_JOBS:-2}"
step="${GUSTGUARD_CI_STEP:-all}"
case "$step" in
  all | build | test) ;;
  *) echo "sanitize/ci.sh: GUSTGUARD_CI_STEP=$step: expected build, test or all" >&2; exit 2 ;;
esac
# -O1, as the sanitizers' documentation advises (reports that point at the line), and less for
# the compiler to do than Release's -O3 on the CI's two cores.
args=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" -DGUSTGUARD_SANITIZE="$san")
read -r -a extra <<< "${GUSTGUARD_CMAKE_ARGS:-}"
args+=("${extra[@]}")
mkdir -p "$build"
log="$build/build.log"
if [[ "$step" != test ]]; then
  echo "sanitize: $build ($san, -j$jobs), log in $log"
  cmake -S "$root" -B "$build" "${args[@]}" >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
  # The CI set: what the services run on a sample's way in, and the rules they call.
  targets=(gustguard-plant gustguard-indi gustguard-nmpc gustguard-bound gustguard-logger
           gustguard-sim test_distributed test_samples test_bad_input test_scheme test_dds)
  if [[ $# -gt 0 ]]; then targets=(all); fi
  cmake --build "$build" -j "$jobs" --target "${targets[@]}" >>"$log" 2>&1 ||
    { tail -40 "$log" >&2; exit 1; }
  echo "sanitize: built in ${SECONDS} s"
fi
[[ "$step" == build ]] && exit 0
cd "$build"
if [[ $# -eq 0 ]]; then
  set -- -R '^(system\.(Schemes/|Samples\.|BadInput\.)|unit\.(RunKey|WriterGate|TickGate|LatencyCompensator|Convert|Validation|Guard|Envelope)\.)'
fi
ctest --output-on-failure -j "$jobs" "$@"
