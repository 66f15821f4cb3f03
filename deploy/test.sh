#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole test suite (CTest).
# Extra arguments go to ctest (e.g. deploy/test.sh -L unit, or -R '^closedloop\.').
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
cd "${GUSTGUARD_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "${GUSTGUARD_JOBS:-2}" "$@"
