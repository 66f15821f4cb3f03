#!/usr/bin/env bash
# Builds the fuzz targets in a clang build tree of their own and runs each briefly (CTest label
# fuzz: GG_FUZZ_RUNS inputs, GG_FUZZ_SECONDS at most; docs/security.md, "Fuzzing"). deploy/test.sh
# builds it while the normal tests run (GUSTGUARD_CI_STEP=build, at SCHED_IDLE) and runs it after
# them (GUSTGUARD_CI_STEP=test); the normal build needs no clang.
# Environment: GUSTGUARD_FUZZ_BUILD_DIR (default build-fuzz/), GUSTGUARD_JOBS (2),
# GUSTGUARD_FUZZ_RUNS, GUSTGUARD_FUZZ_SECONDS (per target; defaults in tests/fuzz/CMakeLists.txt),
# GUSTGUARD_CMAKE_ARGS (as deploy/build.sh: .ci/run sets -DGUSTGUARD_WERROR=ON),
# GUSTGUARD_CI_STEP (build: only build; test: only run what was built; default both).
set -euo pipefail
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "fuzz/ci.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build="${GUSTGUARD_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${GUSTGUARD_JOBS:-2}"
step="${GUSTGUARD_CI_STEP:-all}"
case "$step" in
  all | build | test) ;;
  *) echo "fuzz/ci.sh: GUSTGUARD_CI_STEP=$step: expected build, test or all" >&2; exit 2 ;;
esac
cxx=$(command -v clang++-14 || true)
if [[ -z "$cxx" ]]; then
  echo "fuzz/ci.sh: clang++-14 not found (deploy/install-deps.sh installs clang-14)" >&2
  exit 2
fi
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" -DGUSTGUARD_FUZZ=ON
      -DGUSTGUARD_BUILD_TESTS=OFF)
read -r -a extra <<< "${GUSTGUARD_CMAKE_ARGS:-}"
args+=("${extra[@]}")
[[ -n "${GUSTGUARD_FUZZ_RUNS:-}" ]] && args+=(-DGG_FUZZ_RUNS="$GUSTGUARD_FUZZ_RUNS")
[[ -n "${GUSTGUARD_FUZZ_SECONDS:-}" ]] && args+=(-DGG_FUZZ_SECONDS="$GUSTGUARD_FUZZ_SECONDS")
mkdir -p "$build"
log="$build/build.log"
if [[ "$step" != test ]]; then
  echo "fuzz: $build (-j$jobs, clang, ASan+UBSan), log in $log"
  cmake -S "$root" -B "$build" "${args[@]}" >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
  cmake --build "$build" -j "$jobs" --target gg_fuzzers >>"$log" 2>&1 ||
    { tail -40 "$log" >&2; exit 1; }
  echo "fuzz: built in ${SECONDS} s"
fi
[[ "$step" == build ]] && exit 0
cd "$build"
ctest --output-on-failure -j "$jobs" -L fuzz
