#!/usr/bin/env bash
# Configures and builds gustguard (Release) into build/ with two jobs; prints warnings and errors,
# and the log's tail if the build fails. Used by run.sh and test.sh.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${GUSTGUARD_BUILD_DIR:-$root/build}"
jobs="${GUSTGUARD_JOBS:-2}"
mkdir -p "$build"
log="$build/build.log"
: >"$log"
echo "build: $build (-j$jobs), log in $log"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >>"$log" 2>&1 || { cat "$log" >&2; exit 1; }
fi
rc=0
cmake --build "$build" -j "$jobs" >>"$log" 2>&1 || rc=$?
grep -E "(warning|error):" "$log" | sort -u | head -40 >&2 || true
if [[ $rc -ne 0 ]]; then
  tail -40 "$log" >&2
  echo "build: FAILED (exit $rc)" >&2
  exit $rc
fi
