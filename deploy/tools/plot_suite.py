#!/usr/bin/python3
"""Figures for a gustguard suite directory (written by `gustguard-sim --suite NAME --out DIR`).

    deploy/tools/plot_suite.py --suite paper|authority|gustmap|bounds|robustness|flowspeed|recovery|preview DIR

paper: the paper's figures 1-8 (deviations and their bounds, phase portraits, time histories,
tightened constraint tubes, online against offline bound); authority: reductions against flap
effectiveness; gustmap: heat maps of peak pitch and of constraint violation, and the largest
amplitude kept within the limit per frequency; bounds: online against offline bound per
variant, and the step-1 bounds of the pair that parts most; robustness: each draw's LCO against
each factor, per scheme, and the share of draws with the LCO removed; flowspeed: the open-loop
LCO amplitude against airspeed up and down, the flutter speed, and each scheme's LCO against the
plant's airspeed; recovery: each scheme's starts (pitch, pitch rate) recovered or not, against
the tightened set; preview: the share of the prescient reduction against the gust sensor's lead,
per noise, at each flap authority.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEG = 180.0 / math.pi


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = np.array([[float(v) for v in row] for row in r])
    return {name: rows[:, i] for i, name in enumerate(header)} if len(rows) else {}


def run(d, label):
    p = os.path.join(d, "runs", label, "trajectory.csv")
    return read_csv(p) if os.path.exists(p) else None


def devs(d, label):
    p = os.path.join(d, "runs", label, "deviations.csv")
    return read_csv(p) if os.path.exists(p) else None


def B(wbar, l, tau):
    tau = np.asarray(tau, dtype=float)
    return wbar / l ** 2 * (np.expm1(l * tau)) - wbar / l * tau


def save(fig, d, name):
    fig.tight_layout()
    path = os.path.join(d, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(path)


def paper(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    l = s.get("lipschitz", 15.0)
    w = s["wbar"]
    G = s["gust_mps"]
    gs = "%g" % G
    gusts = sorted({f.split("_g")[-1] for f in os.listdir(os.path.join(d, "runs"))
                    if f.startswith("nmpc_6p67hz_g")}, key=float)

    # Fig. 1: deviations of the 15-tick plans and the eq. 21 bound.
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for g in gusts:
        dv = devs(d, "nmpc_6p67hz_g" + g)
        if dv:
            for a in ax:
                a.plot(dv["t"], np.abs(dv["deviation_rad"]) * DEG, ".", ms=2, label="G = %s m/s" % g)
    dv = devs(d, "nmpc_6p67hz_g" + gs)
    if dv:
        order = np.argsort(dv["t"])
        for a in ax:
            a.plot(dv["t"][order], B(w["nmpc_6p67hz"], l, dv["tau_s"][order]) * DEG, "g--", lw=0.8,
                   label="eq. 21, wbar = %.0f" % w["nmpc_6p67hz"])
    ax[0].set_yscale("log")
    ax[0].set_ylim(1e-3, 1e4)
    ax[1].set_xlim(0.2, 0.6)
    ax[1].set_ylim(0, 25)
    for a in ax:
        a.set_xlabel("time [s]")
        a.set_ylabel("|alpha - alpha*| [deg]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    ax[0].set_title("Fig. 1: plan applied over 15 ticks (6.67 Hz)")
    ax[1].set_title("zoom")
    save(fig, d, "fig1_deviations_6p67hz.png")

    # Fig. 2: nominal NMPC at 100 Hz.
    tr = run(d, "nmpc_100hz_g" + gs)
    dv = devs(d, "nmpc_100hz_g" + gs)
    if tr is not None:
        fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        ax[0].plot(tr["t"], tr["alpha"] * DEG, label="real alpha")
        ax[0].plot(tr["t"], tr["alpha_pred_1"] * DEG, "--", label="optimal nominal alpha* (step 1)")
        ax[0].set_ylabel("pitch [deg]")
        if dv:
            ax[1].plot(dv["t"], np.abs(dv["deviation_rad"]) * DEG, label="|deviation|, step 1")
            ax[1].axhline(B(w["nmpc_100hz"], l, s.get("step_s", 0.01)) * DEG, color="r", ls="--",
                          label="eq. 21 step 1, wbar = %.0f" % w["nmpc_100hz"])
        ax[1].set_ylabel("[deg]")
        ax[1].set_xlabel("time [s]")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        ax[0].set_title("Fig. 2: nominal NMPC at 100 Hz, G = %s m/s" % gs)
        save(fig, d, "fig2_nmpc_100hz.png")

    ol = run(d, "open_loop")
    schemes = [("open_loop", "open loop"), ("nmpc_100hz_g" + gs, "nominal NMPC"),
               ("robust_nmpc", "robust NMPC"), ("indi_robust_nmpc", "INDI-coupled robust NMPC")]
    # Fig. 3: phase portraits.
    ind = run(d, "indi_robust_nmpc")
    if ol is not None and ind is not None:
        fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
        for tr_, lab in ((ol, "open loop"), (ind, "INDI-coupled robust NMPC")):
            ax[0].plot(tr_["h"] * 1e3, tr_["hdot"] * 1e3, lw=0.8, label=lab)
            ax[1].plot(tr_["alpha"] * DEG, tr_["alphadot"] * DEG, lw=0.8, label=lab)
        ax[0].set_xlabel("h [mm]")
        ax[0].set_ylabel("dh/dt [mm/s]")
        ax[1].set_xlabel("alpha [deg]")
        ax[1].set_ylabel("dalpha/dt [deg/s]")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        fig.suptitle("Fig. 3: phase portraits, G = %s m/s" % gs)
        save(fig, d, "fig3_phase_portraits.png")

    # Fig. 4: time histories.
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for lab, name in schemes:
        tr_ = run(d, lab)
        if tr_ is None:
            continue
        ax[0].plot(tr_["t"], tr_["h"] * 1e3, lw=0.9, label=name)
        ax[1].plot(tr_["t"], tr_["alpha"] * DEG, lw=0.9, label=name)
    ax[0].set_ylabel("plunge [mm]")
    ax[1].set_ylabel("pitch [deg]")
    ax[1].axhline(20, color="k", ls=":", lw=0.7)
    ax[1].axhline(-20, color="k", ls=":", lw=0.7)
    ax[1].set_xlabel("time [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    ax[0].set_title("Fig. 4: open loop and closed loop, G = %s m/s" % gs)
    save(fig, d, "fig4_time_histories.png")

    def tube(a, tr_, title):
        t = tr_["t"]
        a.fill_between(t, (tr_["alpha_pred_1"] - B(tr_["wbar_used"], l, s.get("step_s", 0.01))) * DEG,
                       (tr_["alpha_pred_1"] + B(tr_["wbar_used"], l, s.get("step_s", 0.01))) * DEG,
                       color="tab:blue", alpha=0.25, label="alpha* +- B_a(1)")
        a.plot(t, tr_["alpha"] * DEG, "r", lw=0.9, label="real alpha")
        a.plot(t, tr_["alpha_hi_1"] * DEG, "k--", lw=0.7, label="tightened bound (step 1)")
        a.plot(t, tr_["alpha_lo_1"] * DEG, "k--", lw=0.7)
        a.set_xlim(0, 1.5)
        a.set_title(title)
        a.set_xlabel("time [s]")
        a.set_ylabel("pitch [deg]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)

    rob = run(d, "robust_nmpc")
    if rob is not None and ind is not None:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        tube(ax[0], rob, "Fig. 5 (a): robust NMPC")
        tube(ax[1], ind, "Fig. 5 (b): INDI-coupled robust NMPC")
        save(fig, d, "fig5_tightened_tubes.png")

    on = run(d, "indi_robust_nmpc_online")
    if on is not None and ol is not None:
        fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        for tr_, lab in ((ol, "open loop"), (on, "INDI-coupled robust NMPC, online wbar")):
            ax[0].plot(tr_["t"], tr_["h"] * 1e3, lw=0.9, label=lab)
            ax[1].plot(tr_["t"], tr_["alpha"] * DEG, lw=0.9, label=lab)
        ax[0].set_ylabel("plunge [mm]")
        ax[1].set_ylabel("pitch [deg]")
        ax[1].set_xlabel("time [s]")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        ax[0].set_title("Fig. 6: online estimation of wbar, G = %s m/s" % gs)
        save(fig, d, "fig6_online.png")

        # Fig. 7: deviation at step 1 and three bounds.
        dv = devs(d, "indi_robust_nmpc_online")
        fig, ax = plt.subplots(figsize=(9, 4))
        step = s.get("step_s", 0.01)
        if dv:
            ax.plot(dv["t"], np.abs(dv["deviation_rad"]) * DEG, "k--", lw=0.9, label="|deviation| (online run)")
        ax.axhline(B(w["nmpc_100hz"], l, step) * DEG, color="r", label="eq. 21, wbar = %.0f (nominal NMPC)" % w["nmpc_100hz"])
        ax.axhline(B(w["indi_robust_nmpc"], l, step) * DEG, color="g", ls=":",
                   label="eq. 21, wbar = %.0f (INDI-coupled, offline)" % w["indi_robust_nmpc"])
        ax.plot(on["t"], B(on["wbar_used"], l, step) * DEG, "b-.", lw=0.9, label="eq. 21, online wbar (as used)")
        ax.set_xlim(0, 2.0)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("pitch deviation at step 1 [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title("Fig. 7: deviations and their bounds")
        save(fig, d, "fig7_bounds_online_offline.png")

        fig, ax = plt.subplots(figsize=(7, 4))
        tube(ax, on, "Fig. 8: tightened constraints, online wbar")
        save(fig, d, "fig8_online_tube.png")


def authority(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    rows = s["rows"]
    k = [r["scale"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, lab in (("nmpc", "nominal NMPC"), ("robust_nmpc", "robust NMPC"),
                     ("indi_robust_nmpc", "INDI-coupled robust NMPC"),
                     ("indi_robust_nmpc_online", "INDI-coupled, online"),
                     ("disturbance_aware_nmpc", "disturbance-aware NMPC"), ("prescient", "prescient bound")):
        if all(key in r for r in rows):
            ax.plot(k, [r[key]["pitch_reduction_pct"] for r in rows], "o-", label=lab)
    for v, lab in ((6.54, "paper: nominal"), (19.72, "paper: robust"), (33.70, "paper: INDI-coupled")):
        ax.axhline(v, ls=":", lw=0.8, color="gray")
        ax.text(k[-1], v, lab, fontsize=7, ha="right", va="bottom")
    ax.set_xscale("log")
    ax.set_xlabel("flap effectiveness scale (c_lb, c_mb)")
    ax.set_ylabel("peak pitch reduction [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Peak-pitch reduction against flap authority")
    save(fig, d, "authority_pitch_reduction.png")


def gustmap(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    A, F, S = s["amplitudes_mps"], s["frequencies_hz"], s["schemes"]
    for key, name, label in (("peak_pitch_deg", "gustmap_peak_pitch.png", "peak pitch [deg]"),
                             ("time_above_20deg_s", "gustmap_violation.png", "time above 20 deg [s]")):
        fig, axes = plt.subplots(1, len(S), figsize=(3.6 * len(S), 3.8), squeeze=False)
        vmax = max(c[key] for c in s["cells"])
        for ax, sc in zip(axes[0], S):
            m = np.zeros((len(F), len(A)))
            for c in s["cells"]:
                if c["scheme"] == sc:
                    m[F.index(c["frequency_hz"]), A.index(c["amplitude_mps"])] = c[key]
            im = ax.imshow(m, origin="lower", aspect="auto", vmin=0, vmax=vmax, cmap="viridis")
            if key == "peak_pitch_deg":
                ax.contour(m, levels=[s["limit_deg"]], colors="w", linewidths=1)
            ax.set_xticks(range(len(A)))
            ax.set_xticklabels(["%g" % a for a in A], fontsize=7)
            ax.set_yticks(range(len(F)))
            ax.set_yticklabels(["%g" % f for f in F], fontsize=7)
            ax.set_xlabel("amplitude [m/s]")
            if sc == S[0]:
                ax.set_ylabel("frequency [Hz]")
            ax.set_title(sc, fontsize=8)
        fig.colorbar(im, ax=axes[0].tolist(), label=label)
        fig.suptitle(label + " over the gust map")
        path = os.path.join(d, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print(path)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for sc in S:
        pts = sorted((c["frequency_hz"], c["largest_amplitude_mps"]) for c in s["largest_amplitude"] if c["scheme"] == sc)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=sc)
    ax.set_xlabel("gust frequency [Hz]")
    ax.set_ylabel("largest amplitude within +-%g deg [m/s]" % s["limit_deg"])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, d, "gustmap_largest_amplitude.png")


def bounds(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    rows = s["rows"]
    names = [r["variant"] for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4))
    y = range(len(rows))
    ax.barh(y, [abs(r["trajectories"]["max_pitch_difference_deg"]) + 1e-12 for r in rows], color="C0")
    ax.set_xscale("log")
    ax.set_yticks(list(y))
    ax.set_yticklabels(names, fontsize=7)
    ax.set_xlabel("max |pitch online - pitch offline| [deg] (1e-12 = equal)")
    ax.grid(alpha=0.3, axis="x")
    ax.set_title("Online against offline bound, per variant")
    save(fig, d, "bounds_pitch_difference.png")
    worst = max(rows, key=lambda r: r["trajectories"]["max_pitch_difference_deg"])
    off, on = run(d, "offline_" + worst["variant"]), run(d, "online_" + worst["variant"])
    if off is None or on is None:
        return
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for r, lab, st in ((off, "offline", "r-"), (on, "online", "b--")):
        ax[0].plot(r["t"], r["alpha"] * DEG, st, lw=0.9, label="pitch, " + lab)
        ax[1].plot(r["t"], r["alpha_hi_1"] * DEG, st, lw=0.9, label="step-1 upper bound, " + lab)
        ax[1].plot(r["t"], r["alpha_pred_1"] * DEG, st, lw=0.5, alpha=0.5, label="predicted pitch, " + lab)
    ax[0].set_ylabel("pitch [deg]")
    ax[1].set_ylabel("[deg]")
    ax[1].set_xlabel("time [s]")
    ax[1].set_xlim(0, 2.0)
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    ax[0].set_title("Largest online/offline difference: " + worst["what"])
    save(fig, d, "bounds_worst_pair.png")


def robustness(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    schemes = [r["scheme"] for r in s["schemes"]]
    factors = [f["name"] for f in s["factors"]] + ["noise_scale"]
    thr = s["lco_removed_deg"]
    cols = 4
    rows_n = (len(factors) + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.4 * cols, 3.0 * rows_n), squeeze=False)
    for i, fn in enumerate(factors):
        ax = axes[i // cols][i % cols]
        for j, sc in enumerate(schemes):
            runs = [r for r in s["runs"] if r["scheme"] == sc]
            ax.scatter([r["factors"][fn] for r in runs],
                       [max(r["lco_pitch_amplitude_deg"], 1e-4) for r in runs],
                       s=6, alpha=0.6, color="C%d" % j, label=sc)
        ax.axhline(thr, color="k", lw=0.8, ls="--")
        ax.set_yscale("log")
        ax.set_xlabel(fn)
        ax.set_ylabel("LCO [deg]")
        ax.grid(alpha=0.3)
    for i in range(len(factors), rows_n * cols):
        axes[i // cols][i % cols].axis("off")
    axes[0][0].legend(fontsize=6, markerscale=2)
    fig.suptitle("Robustness: each draw's LCO (half peak-to-peak, last second) against each "
                 "plant factor; dashed: %g deg" % thr, fontsize=9)
    save(fig, d, "robustness_factors.png")
    fig, ax = plt.subplots(figsize=(8, 3.2))
    x = np.arange(len(schemes))
    ax.bar(x - 0.2, [100 * r["lco_removed_share"] for r in s["schemes"]], 0.4,
           label="LCO removed (half peak-to-peak < %g deg)" % thr)
    ax.bar(x + 0.2, [100 * r["lco_removed_rms_share"] for r in s["schemes"]], 0.4,
           label="removed by RMS (sqrt(2) RMS < %g deg)" % thr)
    ax.set_xticks(x)
    ax.set_xticklabels(schemes, fontsize=7)
    ax.set_ylabel("draws [%]")
    ax.set_ylim(0, 105)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7)
    ax.set_title("%d draws" % s["draws"])
    save(fig, d, "robustness_removed.png")


def flowspeed(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for key, st, lab in (("up", "b.-", "up, from %g deg" % s["small_start_deg"]),
                         ("down", "r.--", "down, from %g deg" % s["large_start_deg"])):
        pts = s["open_loop"][key]
        ax[0].plot([p["U"] for p in pts], [p["lco_pitch_amplitude_deg"] for p in pts], st, label=lab)
    ax[0].axvline(s["flutter_speed_mps"], color="k", lw=0.8, ls=":",
                  label="linear flutter %.2f m/s" % s["flutter_speed_mps"])
    ax[0].set_xlabel("airspeed U [m/s]")
    ax[0].set_ylabel("open-loop LCO amplitude [deg]")
    ax[0].set_title("Open loop, no gust: continuation up and down")
    ax[0].legend(fontsize=7)
    for j, sc in enumerate(s["schemes"]):
        ax[1].plot([p["U"] for p in sc["points"]],
                   [max(p["lco_pitch_amplitude_deg"], 1e-4) for p in sc["points"]], ".-",
                   color="C%d" % j, label=sc["scheme"])
    ax[1].axhline(0.05, color="k", lw=0.8, ls="--")
    ax[1].axvline(s["model_U_mps"], color="k", lw=0.8, ls=":")
    ax[1].set_yscale("log")
    ax[1].set_xlabel("plant airspeed U [m/s] (model: %g)" % s["model_U_mps"])
    ax[1].set_ylabel("LCO amplitude [deg]")
    ax[1].set_title("Schemes designed at %g m/s, G = %g m/s" % (s["model_U_mps"], s["gust_mps"]))
    ax[1].legend(fontsize=6)
    for a in ax:
        a.grid(alpha=0.3)
    save(fig, d, "flowspeed.png")


def recovery(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    n = len(s["schemes"])
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4), sharey=True, squeeze=False)
    marks = {"R": ("o", "C2", "recovered"), "L": ("x", "C3", "LCO kept"),
             "X": ("s", "k", "beyond the limit")}
    for ax, sc in zip(axes[0], s["schemes"]):
        for key, (m, c, lab) in marks.items():
            pts = [p for p in sc["points"] if p["outcome"] == key]
            ax.scatter([p["alpha0_deg"] for p in pts], [p["alphadot0"] for p in pts], marker=m,
                       color=c, s=18, label=lab)
        ax.axvline(sc["step1_bound_deg"], color="C0", lw=1, label="tightened bound")
        ax.axvline(s["limit_deg"], color="k", lw=0.8, ls="--", label="%g deg" % s["limit_deg"])
        ax.set_title(sc["scheme"], fontsize=8)
        ax.set_xlabel("initial pitch [deg]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("initial pitch rate [rad/s]")
    axes[0][0].legend(fontsize=6)
    save(fig, d, "recovery.png")


def preview(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    n = len(s["scales"])
    fig, axes = plt.subplots(1, n, figsize=(5.5 * n, 4), sharey=True, squeeze=False)
    for ax, sc in zip(axes[0], s["scales"]):
        leads = [r["lead_ms"] for r in sc["leads"]]
        for j, noise in enumerate(s["noises"]):
            ax.plot(leads, [r["cells"][j]["share_pct"] for r in sc["leads"]], ".-",
                    color="C%d" % j, label="noise %g %%" % (100 * noise))
        ax.axhline(sc["decay"]["share_pct"], color="k", lw=0.8, ls=":",
                   label="decay law, no preview")
        ax.axhline(100, color="k", lw=0.8)
        ax.axvline(150, color="k", lw=0.8, ls="--", label="horizon 150 ms")
        ax.set_xlabel("sensor lead [ms]")
        ax.set_title("%gx flap authority (prescient %.2f deg)" % (sc["scale"], sc["prescient_deg"]))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("share of the prescient pitch reduction [%]")
    axes[0][0].legend(fontsize=7)
    save(fig, d, "preview.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", required=True,
                    choices=["paper", "authority", "gustmap", "bounds", "robustness", "flowspeed",
                             "recovery", "preview"])
    ap.add_argument("dir")
    a = ap.parse_args()
    if not os.path.exists(os.path.join(a.dir, "summary.json")):
        sys.exit("plot_suite: %s: no summary.json" % a.dir)
    {"paper": paper, "authority": authority, "gustmap": gustmap, "bounds": bounds,
     "robustness": robustness, "flowspeed": flowspeed, "recovery": recovery,
     "preview": preview}[a.suite](a.dir)


if __name__ == "__main__":
    main()
