#!/usr/bin/env bash
# Configures and builds gustguard (Release) into build/ with two jobs; prints warnings and errors,
# and the log's tail if the build fails. Used by run.sh and test.sh.
# Environment: GUSTGUARD_BUILD_DIR (default build/), GUSTGUARD_JOBS (2), GUSTGUARD_CMAKE_ARGS
# (extra configure arguments, e.g. "-DGUSTGUARD_WERROR=ON -DGUSTGUARD_SANITIZE=thread"; given,
# they are applied to an existing build directory too).
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "build.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${GUSTGUARD_BUILD_DIR:-$root/build}"
jobs="${GUSTGUARD_JOBS:-2}"
mkdir -p "$build"
log="$build/build.log"
: >"$log"
echo "build: $build (-j$jobs), log in $log"
read -r -a cmake_args <<< "${GUSTGUARD_CMAKE_ARGS:-}"
if [[ ! -f "$build/CMakeCache.txt" || ${#cmake_args[@]} -gt 0 ]]; then
  echo "build: cmake -DCMAKE_BUILD_TYPE=Release ${cmake_args[*]}"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "${cmake_args[@]}" >>"$log" 2>&1 ||
    { cat "$log" >&2; exit 1; }
fi
rc=0
cmake --build "$build" -j "$jobs" >>"$log" 2>&1 || rc=$?
grep -E "(warning|error):" "$log" | sort -u | head -40 >&2 || true
if [[ $rc -ne 0 ]]; then
  tail -40 "$log" >&2
  echo "build: FAILED (exit $rc)" >&2
  exit $rc
fi
