#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the headline scenario and plots it.
#   deploy/run.sh [--out DIR] [--scenario FILE]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/runs/$(date -u +%Y%m%dT%H%M%SZ)"
scenario="$root/deploy/scenarios/openloop_g4.yaml"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    -h|--help) sed -n 2,3p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument '$1' (expected --out DIR, --scenario FILE)" >&2; exit 2 ;;
  esac
done
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
bin="${GUSTGUARD_BUILD_DIR:-$root/build}/bin"
"$bin/gustguard-sim" --scenario "$scenario" --out "$out"
"$root/tools/plot_run.py" "$out" >/dev/null
echo
echo "results: $out"
echo "  summary.json, trajectory.csv, manifest.json, time_history.png, phase_portraits.png"
