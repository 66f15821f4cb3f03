#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole test suite (CTest) while the
# fuzz and sanitizer trees build at idle priority, then the fuzz targets briefly and the sanitizer
# build's tests.
# Extra arguments go to ctest (e.g. deploy/test.sh -L unit, or -R '^closedloop\.').
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
# On the way out, the idle builds (below) stop with the script.
bg=""
trap 'rc=$?; if [[ -n "$bg" ]]; then kill -- "-$bg" 2>/dev/null || true; fi
      if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "test.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Each phase says its wall and CPU seconds on the way out: where CI's minutes go.
phase() {
  local TIMEFORMAT="test.sh: phase $1: %0R s wall, %0U s user, %0S s sys"
  shift
  time "$@"
}
whole=0
[[ $# -eq 0 ]] && whole=1
fuzz=0
if [[ "${GUSTGUARD_FUZZ:-1}" != 0 ]] && { [[ $whole == 1 ]] || [[ " $* " == *" fuzz "* ]]; }; then
  fuzz=1
fi
sanitize=0
[[ "${GUSTGUARD_SANITIZE_CI:-1}" != 0 && $whole == 1 ]] && sanitize=1
phase deps "$root/deploy/install-deps.sh"
phase build "$root/deploy/build.sh"
build_dir="${GUSTGUARD_BUILD_DIR:-$root/build}"
# The fuzz and sanitizer trees (tests/fuzz/ci.sh, tests/sanitize/ci.sh) build while the suite
# runs, at SCHED_IDLE: the suite mostly waits on its processes (a third of two cores busy), the
# builds take the rest, and no test waits for them (realtime threads preempt them at once).
bg_log="$build_dir/idle-builds.log"
if [[ $fuzz == 1 || $sanitize == 1 ]]; then
  idle=(nice -n 19)
  if chrt -i 0 true 2>/dev/null; then idle=(chrt -i 0 nice -n 19); fi
  # A session of its own, so that a failure here stops the whole build with it (EXIT trap).
  GUSTGUARD_CI_STEP=build setsid --wait "${idle[@]}" bash -c '
    set -e
    start=$SECONDS
    if [[ $1 == 1 ]]; then "$3/tests/fuzz/ci.sh"; fi
    if [[ $2 == 1 ]]; then "$3/tests/sanitize/ci.sh"; fi
    echo "idle builds: done in $((SECONDS - start)) s"' _ "$fuzz" "$sanitize" "$root" \
    >"$bg_log" 2>&1 &
  bg=$!
fi
cd "$build_dir"
phase ctest ctest --output-on-failure -j "${GUSTGUARD_JOBS:-2}" "$@"
if [[ -n "$bg" ]]; then
  bg_rc=0
  phase idle-builds-wait wait "$bg" || bg_rc=$?
  bg=""
  cat "$bg_log"
  if [[ $bg_rc != 0 ]]; then
    echo "test.sh: the fuzz or sanitizer build failed (exit $bg_rc; $bg_log)" >&2
    exit 1
  fi
fi
# The fuzz targets, briefly, in a clang build tree of their own (tests/fuzz/ci.sh): with the
# whole suite, or when asked for (-L fuzz); GUSTGUARD_FUZZ=0 leaves them out.
if [[ $fuzz == 1 ]]; then
  GUSTGUARD_CI_STEP=test phase fuzz "$root/tests/fuzz/ci.sh"
fi
# The sanitizer build (tests/sanitize/ci.sh: ASan+UBSan, the tests of the services' receive
# paths) in a build tree of its own, with the whole suite; GUSTGUARD_SANITIZE_CI=0 leaves it out.
if [[ $sanitize == 1 ]]; then
  GUSTGUARD_CI_STEP=test phase sanitize "$root/tests/sanitize/ci.sh"
fi
