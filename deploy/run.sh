#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the paper study end to end
# (gustguard-sim --suite paper), then prints its result table and where everything is.
#   deploy/run.sh [--out DIR] [--quick]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/runs/$(date -u +%Y%m%dT%H%M%SZ)"
quick=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --quick) quick=(--quick); shift ;;
    -h|--help) sed -n 2,4p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument '$1' (expected --out DIR, --quick)" >&2; exit 2 ;;
  esac
done
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
bin="${GUSTGUARD_BUILD_DIR:-$root/build}/bin"
"$bin/gustguard-sim" --suite paper --out "$out/paper" "${quick[@]}"
echo
sed -n '/^## Peak plunge/,/^## Offline/p' "$out/paper/report.md" | sed '$d'
echo
echo "results: $out/paper"
echo "  report.md (every table beside the paper's), summary.json, manifest.json, fig1..fig8 PNGs, runs/"
