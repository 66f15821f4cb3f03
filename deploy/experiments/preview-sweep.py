#!/usr/bin/env python3
"""preview_nmpc against the gust sensor's lead, noise and bandwidth, and at 3x flap authority.

    deploy/experiments/preview-sweep.py --out DIR [--bin DIR] [--quick] [--map]

Runs `gustguard-sim` on deploy/scenarios/preview_nmpc_g4.yaml with sensors.gust_preview changed
(lead 0, 10, 20, 40, 60, 100, 150 ms x noise 0, 2, 5, 10 % of the gust amplitude; bandwidth at
100 ms and 5 %; the same lead x noise at 3x c_lb and c_mb) and writes DIR/report.md with the
share of the prescient pitch reduction. The worker's still-air band scales with the noise (0.75
of its standard deviation: 0.15 m/s at 5 %). Prescient bounds and open loop from docs/results.md
(sections 1 and 3: 24.079 deg open loop, prescient 22.392 deg at 1x and 16.79 deg at 3x).
--map instead: the base scenario's sensor at each frequency of the gust map with the largest
amplitude the INDI-coupled scheme keeps within 20 deg (docs/results.md, section 4), gust + 1.5 s
as the map runs; DIR/map.md says whether preview_nmpc keeps it too, and the largest amplitude
preview_nmpc keeps (bisection to 0.05 m/s up to 1 m/s above the INDI-coupled one).
"""
import argparse
import json
import os
import subprocess
import sys

# deploy/ of a checkout (programs in build/bin) or P/share/gustguard of an installed prefix
# (programs in P/bin).
DEPLOY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if os.path.basename(DEPLOY) == "gustguard" and os.path.basename(os.path.dirname(DEPLOY)) == "share":
    BIN = os.path.join(os.path.dirname(os.path.dirname(DEPLOY)), "bin")
else:
    BIN = os.path.join(os.path.dirname(DEPLOY), "build", "bin")
OPEN_LOOP = 24.079
PRESCIENT = {1: 22.392, 3: 16.79}
LEADS = [0, 10, 20, 40, 60, 100, 150]
NOISES = [0, 2, 5, 10]
BANDWIDTHS = [0, 100, 50, 20, 10]


# docs/results.md, section 4: the INDI-coupled scheme's largest amplitude within 20 deg [m/s].
MAP_HELD = {0.5: 5.28, 1: 5.34, 2: 3.47, 3: 2.94, 4: 2.72, 5: 2.66}


def scenario(lead, noise_pct, bandwidth, scale, amplitude=4.0, frequency=2.0, duration=5.0):
    noise = noise_pct / 100.0
    deadband = 0.75 * noise * amplitude
    text = f"""description: preview sweep
duration_s: {duration:g}
gust: {{amplitude_mps: {amplitude:g}, frequency_hz: {frequency:g}, start_s: 0.0}}
parameters: paper
controller:
  scheme: preview_nmpc
  nmpc_period_ticks: 1
  wbar: 1200
  preview_nmpc: {{decay_s: 0.02, smooth_ms: 20, deadband_mps: {deadband:g}}}
sensors:
  gust_preview: {{lead_ms: {lead}, noise_fraction: {noise:g}, bandwidth_hz: {bandwidth}, rate_hz: 1000, seed: 1}}
"""
    if scale != 1:
        # c_lb, c_mb of deploy/params/paper.yaml scaled, as --suite authority does.
        text += f"parameter_overrides: {{c_lb: {3.358 * scale:g}, c_mb: {-0.635 * scale:g}}}\n"
    return text


def run(bin_dir, out, name, text):
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    f = os.path.join(d, "scenario.yaml")
    with open(f, "w") as fh:
        fh.write(text)
    r = subprocess.run([os.path.join(bin_dir, "gustguard-sim"), "--scenario", f, "--out",
                        os.path.join(d, "run")], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{name}: gustguard-sim exit {r.returncode}: {r.stderr}")
    with open(os.path.join(d, "run", "summary.json")) as fh:
        return json.load(fh)


def share(s, scale):
    return 100.0 * (OPEN_LOOP - s["peak_pitch_deg"]) / (OPEN_LOOP - PRESCIENT[scale])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--bin", default=os.environ.get("GUSTGUARD_BIN", BIN))
    ap.add_argument("--quick", action="store_true", help="leads 0, 40, 100 ms; noise 0, 5 %%")
    ap.add_argument("--map", action="store_true", help="the gust map's held amplitudes only")
    a = ap.parse_args()
    if a.map:
        lines = ["| frequency (Hz) | INDI-coupled holds (m/s) | preview_nmpc peak pitch there (deg) "
                 "| kept within 20 deg | preview_nmpc holds (m/s) |", "|---|---|---|---|---|"]

        def peak(f, amp):
            name = f"map_{f:g}hz_{amp:.2f}"
            return run(a.bin, a.out, name, scenario(100, 5, 50, 1, amp, f, 1.0 / f + 1.5))[
                "peak_pitch_deg"]

        for f, amp in MAP_HELD.items():
            pk = peak(f, amp)
            lo, hi = amp, amp + 1.0  # kept, not known
            if pk > 20.0:
                lo, hi = amp - 1.0, amp
            if peak(f, hi) <= 20.0:
                lo = hi
            while hi - lo > 0.05 + 1e-9:
                mid = round(0.5 * (lo + hi), 3)
                if peak(f, mid) <= 20.0:
                    lo = mid
                else:
                    hi = mid
            lines.append(f"| {f:g} | {amp:.2f} | {pk:.3f} | {'yes' if pk <= 20.0 else 'no'} | "
                         f"{lo:.2f} |")
        with open(os.path.join(a.out, "map.md"), "w") as fh:
            fh.write("\n".join(lines) + "\n")
        print("\n".join(lines))
        return
    leads, noises = (LEADS, NOISES) if not a.quick else ([0, 40, 100], [0, 5])
    lines = ["| lead (ms) | " + " | ".join(f"noise {n} %" for n in noises) + " |",
             "|---|" + "---|" * len(noises)]
    res = {}
    for scale in (1, 3):
        if scale == 3:
            lines += ["", "At 3x flap authority (c_lb, c_mb x 3; prescient 16.79 deg):", "",
                      lines[0], lines[1]]
        for lead in leads:
            cells = []
            for n in noises:
                s = run(a.bin, a.out, f"x{scale}_lead{lead}_noise{n}", scenario(lead, n, 50, scale))
                res[(scale, lead, n)] = s
                cells.append(f"{share(s, scale):.1f} % ({s['peak_pitch_deg']:.3f} deg, LCO "
                             f"{s['lco_pitch_amplitude_deg']:.4f})")
            lines.append(f"| {lead} | " + " | ".join(cells) + " |")
    lines += ["", "Sensor bandwidth at 100 ms and 5 % (1x):", "",
              "| bandwidth (Hz) | share of prescient | peak pitch (deg) | LCO (deg) | residue sup |",
              "|---|---|---|---|---|"]
    for bw in BANDWIDTHS:
        s = run(a.bin, a.out, f"bw{bw}", scenario(100, 5, bw, 1))
        lines.append(f"| {bw if bw else 'none (no lag)'} | {share(s, 1):.1f} % | "
                     f"{s['peak_pitch_deg']:.3f} | {s['lco_pitch_amplitude_deg']:.4f} | "
                     f"{s['residue_alpha_sup']:.0f} |")
    head = ("Share of the prescient pitch reduction at G = 4 m/s, 2 Hz (peak pitch, LCO amplitude "
            "over the last second); sensor at 50 Hz bandwidth, 1 kHz, seed 1; 20 ms averaging, "
            "still-air band 0.75 of the noise's std; `deploy/experiments/preview-sweep.py`.\n\n")
    with open(os.path.join(a.out, "report.md"), "w") as fh:
        fh.write(head + "\n".join(lines) + "\n")
    print(head + "\n".join(lines))


if __name__ == "__main__":
    main()
