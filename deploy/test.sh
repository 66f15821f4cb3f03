#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole test suite (CTest), then the
# fuzz targets briefly and the sanitizer build's tests.
# Extra arguments go to ctest (e.g. deploy/test.sh -L unit, or -R '^closedloop\.').
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "test.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Each phase says its wall and CPU seconds on the way out: where CI's minutes go.
phase() {
  local TIMEFORMAT="test.sh: phase $1: %0R s wall, %0U s user, %0S s sys"
  shift
  time "$@"
}
phase deps "$root/deploy/install-deps.sh"
phase build "$root/deploy/build.sh"
cd "${GUSTGUARD_BUILD_DIR:-$root/build}"
phase ctest ctest --output-on-failure -j "${GUSTGUARD_JOBS:-2}" "$@"
# The fuzz targets, briefly, in a clang build tree of their own (tests/fuzz/ci.sh): with the
# whole suite, or when asked for (-L fuzz); GUSTGUARD_FUZZ=0 leaves them out.
if [[ "${GUSTGUARD_FUZZ:-1}" != 0 ]] && { [[ $# -eq 0 ]] || [[ " $* " == *" fuzz "* ]]; }; then
  phase fuzz "$root/tests/fuzz/ci.sh"
fi
# The sanitizer build (tests/sanitize/ci.sh: ASan+UBSan, the tests of the services' receive
# paths) in a build tree of its own, with the whole suite; GUSTGUARD_SANITIZE_CI=0 leaves it out.
if [[ "${GUSTGUARD_SANITIZE_CI:-1}" != 0 ]] && [[ $# -eq 0 ]]; then
  phase sanitize "$root/tests/sanitize/ci.sh"
fi
