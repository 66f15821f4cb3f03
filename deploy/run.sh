#!/usr/bin/env bash
# The main job: installs what is missing, builds, then
#   1. runs the headline scenario distributed (INDI-coupled robust NMPC with the online bound,
#      G = 4 m/s: five services over Fast DDS on loopback, lockstep clock) with deploy/launch.sh,
#   2. runs the open loop in-process beside it and plots both,
#   3. runs the paper study (gustguard-sim --suite paper) with its figures,
# and prints the result tables and where everything is.
#   deploy/run.sh [--out DIR] [--quick] [--clock lockstep|realtime]
set -euo pipefail
# A command that fails unexpectedly is named on the way out (deliberate exits say why themselves).
trap 'failed="$BASH_COMMAND (line $LINENO)"' ERR
trap 'rc=$?; if [ $rc != 0 ] && [ -n "${failed:-}" ]; then echo "run.sh: failed: $failed" >&2; fi' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/runs/$(date -u +%Y%m%dT%H%M%SZ)"
quick=()
clock=lockstep
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out|--clock) [[ $# -ge 2 ]] || { echo "run.sh: $1 needs a value" >&2; exit 2; } ;;
  esac
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --quick) quick=(--quick); shift ;;
    --clock) clock="$2"; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument '$1' (expected --out DIR, --quick, --clock lockstep|realtime)" >&2; exit 2 ;;
  esac
done
case "$clock" in lockstep|realtime) ;; *) echo "run.sh: --clock lockstep|realtime, not '$clock'" >&2; exit 2 ;; esac
if [[ -e "$out" && ! -d "$out" ]]; then echo "run.sh: --out $out: exists and is not a directory" >&2; exit 2; fi
mkdir -p -- "$out" 2>/dev/null || { echo "run.sh: --out $out: cannot make the directory" >&2; exit 2; }
"$root/deploy/install-deps.sh"
"$root/deploy/build.sh"
bin="${GUSTGUARD_BUILD_DIR:-$root/build}/bin"

echo "== 1. distributed headline run ($clock)"
GUSTGUARD_BIN="$bin" "$root/deploy/launch.sh" \
  --scenario "$root/deploy/scenarios/indi_robust_nmpc_online_g4.yaml" --out "$out/headline" --clock "$clock"
echo "== 2. open loop, in-process, for comparison"
"$bin/gustguard-sim" --scenario "$root/deploy/scenarios/openloop_g4.yaml" --out "$out/open_loop" --log-level warn
"$root/deploy/tools/plot_run.py" "$out/headline" --compare "$out/open_loop" >/dev/null
echo "== 3. the paper study"
"$bin/gustguard-sim" --suite paper --out "$out/paper" "${quick[@]}"

echo
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
h = json.load(open(f"{out}/headline/summary.json"))
o = json.load(open(f"{out}/open_loop/summary.json"))
print("Headline run (distributed, INDI-coupled robust NMPC, online wbar, G = 4 m/s):")
print(f"| | open loop | headline | reduction |\n|---|---|---|---|")
for k, unit, f in (("peak_pitch_deg", "deg", 1), ("peak_plunge_m", "mm", 1e3)):
    print(f"| {k.replace('_deg','').replace('_m','')} ({unit}) | {o[k]*f:.3f} | {h[k]*f:.3f} | {100*(o[k]-h[k])/o[k]:.2f} % |")
print(f"| LCO amplitude (deg) | {o['lco_pitch_amplitude_deg']:.3f} | {h['lco_pitch_amplitude_deg']:.4f} | |")
print(f"| time above 20 deg (s) | {o['time_above_20deg_s']:.3f} | {h['time_above_20deg_s']:.3f} | |")
for hop, v in h.get("latency_ms", {}).items():
    print(f"| latency {hop} (ms) | | median {v['median']:.3f}, p99 {v['p99']:.3f}, max {v['max']:.3f} | |")
PY
echo
sed -n '/^## Peak plunge/,/^## Offline/p' "$out/paper/report.md" | sed '$d'
echo "results: $out"
echo "  headline/  distributed run: log.db, trajectory.csv, summary.json, manifest.json, logs/, time_history.png, phase_portraits.png"
echo "  paper/     report.md (every table beside the paper's), summary.json, manifest.json, fig1..fig8 PNGs, runs/"
