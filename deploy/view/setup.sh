#!/usr/bin/env bash
# deploy/view/setup.sh [BUILD_DIR]: the view's npm packages (package.json, package-lock.json
# beside this script: uPlot for the page, @foxglove/ws-protocol, ws, @mcap/core, @mcap/nodejs and
# playwright-core for its tests) into BUILD_DIR/view/node_modules with `npm ci`, then uPlot into
# BUILD_DIR/share/gustguard/web/vendor, where gustguard-bridge serves the page from. Does
# nothing when the installed packages already match the lock file. Exit 77 (what the view tests
# skip on) when node or npm is missing or npm ci fails (offline?); deploy/install-deps.sh
# installs node and npm.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
[ -d "$build" ] || { echo "setup.sh: $build: no build directory" >&2; exit 2; }
build=$(cd "$build" && pwd)
for tool in node npm; do
  command -v $tool >/dev/null || { echo "setup.sh: no $tool (deploy/install-deps.sh installs it)" >&2; exit 77; }
done
dir=$build/view
mkdir -p "$dir"
# Tests that run side by side install once.
exec 9> "$dir/.setup.lock"
flock 9
if ! cmp -s "$here/package-lock.json" "$dir/node_modules/.gustguard-lock.json" 2>/dev/null; then
  cp "$here/package.json" "$here/package-lock.json" "$dir/"
  if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) >&2; then
    echo "setup.sh: npm ci failed in $dir (no network to the npm registry?)" >&2
    exit 77
  fi
  cp "$here/package-lock.json" "$dir/node_modules/.gustguard-lock.json"
fi
vendor=$build/share/gustguard/web/vendor
mkdir -p "$vendor"
cp "$dir/node_modules/uplot/dist/uPlot.iife.min.js" "$dir/node_modules/uplot/dist/uPlot.min.css" "$vendor/"
cp "$dir/node_modules/uplot/LICENSE" "$vendor/uPlot.LICENSE"
