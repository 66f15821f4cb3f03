#include "report.hpp"

#include <sstream>

#include "runner.hpp"

namespace gustguard::study::detail {

using nlohmann::json;

namespace {

// One row of the paper suite's peak table.
void peak_row(std::ostringstream& md, const json& summary, const PublishedFigures& pub,
              const std::string& name, const std::string& shown) {
  const json& r = summary["schemes"][name];
  std::string pap_h = "-", pap_p = "-";
  if (const auto it = pub.reductions.find(name); it != pub.reductions.end()) {
    pap_h = pct(it->second.plunge_pct);
    pap_p = pct(it->second.pitch_pct);
  }
  if (name == "open_loop") pap_p = fmt("%.2f deg", pub.open_loop_peak_pitch_deg);
  const std::string share =
      r.contains("share_of_prescient_pitch_reduction")
          ? fmt("%.0f %%", 100.0 * r["share_of_prescient_pitch_reduction"].get<double>())
          : "-";
  md << "| " << shown << " | " << fmt("%.3f", 1e3 * r["peak_plunge_m"].get<double>()) << " | "
     << pct(r["plunge_reduction_pct"]) << " | " << pap_h << " | "
     << fmt("%.3f", r["peak_pitch_deg"].get<double>()) << " | " << pct(r["pitch_reduction_pct"])
     << " | " << pap_p << " | " << share << " | "
     << fmt("%.3f", r["lco_pitch_amplitude_deg"].get<double>()) << " | "
     << fmt("%.3f", r["time_above_20deg_s"].get<double>()) << " | "
     << (r.contains("max_slack_deg") ? fmt("%.2f", r["max_slack_deg"].get<double>()) : "-")
     << " |\n";
}

// "| a | b | ... |" header with its separator line.
std::string table_header(const std::string& cells, int columns) {
  std::string s = cells + "\n|";
  for (int i = 0; i < columns; ++i) s += "---|";
  return s + "\n";
}

}  // namespace

std::string paper_report(const json& summary, const SuiteOptions& o, double gust_frequency_hz,
                         const PublishedFigures& pub) {
  const double G = summary["gust_mps"], D = summary["duration_s"], wall = summary["wall_s"];
  const json& wb = summary["wbar"];
  const json& id = summary["identification"];
  const double w100 = wb["nmpc_100hz"], w667 = wb["nmpc_6p67hz"], wi = wb["indi_robust_nmpc"];
  const double residue_sup = wb["residue_sup"];
  std::ostringstream md;
  md << "# Paper study (Zhang & Wang, IFASD 2024), reproduced\n\n"
     << "`gustguard-sim --suite paper`" << (o.quick ? " (quick version)" : "") << ", G = " << G
     << " m/s, 1-cos at " << gust_frequency_hz << " Hz, " << D << " s runs. Wall time "
     << fmt("%.1f", wall) << " s with " << o.workers << " worker processes.\n\n";
  md << "## Peak plunge and pitch at G = " << G << " m/s (paper 5.3, 5.4)\n\n"
     << "| scheme | peak plunge (mm) | plunge reduction | paper | peak pitch (deg) | pitch "
        "reduction | paper | share of prescient pitch reduction | LCO amplitude (deg) | time above "
        "20 deg (s) | max slack (deg) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto row = [&](const std::string& name, const std::string& shown) {
    peak_row(md, summary, pub, name, shown);
  };
  row("open_loop", "open loop");
  row("nmpc", "nominal NMPC (100 Hz)");
  row("nmpc_6p67hz", "nominal NMPC (plan over 15 ticks)");
  row("robust_nmpc", fmt("robust NMPC (wbar = %.0f)", w100));
  row("indi_robust_nmpc", fmt("INDI-coupled robust NMPC (wbar = %.0f)", w100));
  row("indi_robust_nmpc_online", "INDI-coupled robust NMPC (online wbar)");
  row("indi_robust_nmpc_residue_bound",
      fmt("INDI-coupled robust NMPC (wbar = residue sup %.0f)", residue_sup));
  row("indi_robust_nmpc_identified_bound",
      fmt("INDI-coupled robust NMPC (wbar = INDI-identified %.0f)", wi));
  if (summary["schemes"].contains("disturbance_aware_nmpc")) {
    row("disturbance_aware_nmpc", fmt("disturbance-aware NMPC (wbar = %.0f)", w100));
  }
  if (summary.contains("prescient")) {
    const json& p = summary["prescient"];
    md << "| prescient bound (gust known, best of " << p["starts"] << " starts) | "
       << fmt("%.3f", 1e3 * p["peak_plunge_m"].get<double>()) << " | "
       << pct(p["plunge_reduction_pct"]) << " | - | "
       << fmt("%.3f", p["peak_pitch_deg"].get<double>()) << " | " << pct(p["pitch_reduction_pct"])
       << " | - | 100 % | - | - | - |\n";
  }
  md << "\nReductions are against this model's open loop (peak pitch "
     << fmt("%.2f", summary["schemes"]["open_loop"]["peak_pitch_deg"].get<double>())
     << " deg; the paper's open loop: " << fmt("%.2f", pub.open_loop_peak_pitch_deg) << " deg). "
     << "The prescient bound is the lowest peak any flap history within +-10 deg reaches with the "
     << "gust known in advance (best local optimum found: an upper bound of the true limit).\n\n";

  const auto worst = [&](const char* k) {
    return std::to_string(id[k]["worst_tick"].get<long>()) + ", " +
           std::to_string(id[k]["worst_step"].get<int>());
  };
  md << "## Offline bounds wbar (paper 5.1, 5.2, 5.4)\n\n"
     << "| bound | ours (rad/s^2) | paper (rad/s^2) | deviations used | worst at (tick, step) "
        "|\n|---|---|---|---|---|\n"
     << "| nominal NMPC, plan over 15 ticks (6.67 Hz), G = 1..4 | " << fmt("%.0f", w667) << " | "
     << fmt("%.0f", pub.wbar_6p67hz) << " | " << id["nmpc_6p67hz"]["deviations"] << " | "
     << worst("nmpc_6p67hz") << " |\n"
     << "| nominal NMPC, 100 Hz, G = 1..4 | " << fmt("%.0f", w100) << " | "
     << fmt("%.0f", pub.wbar_100hz) << " (text also " << fmt("%.0f", pub.wbar_100hz_in_text)
     << ") | " << id["nmpc_100hz"]["deviations"] << " | " << worst("nmpc_100hz") << " |\n"
     << "| INDI-coupled robust NMPC, G = 1..4 | " << fmt("%.0f", wi) << " | "
     << fmt("%.0f", pub.wbar_indi) << " | " << id["indi_robust_nmpc"]["deviations"] << " | "
     << worst("indi_robust_nmpc") << " |\n"
     << "| INDI residue supremum (eq. 15), G = 1..4 | " << fmt("%.0f", residue_sup)
     << " | - | - | - |\n"
     << "| online bound, mean / max over the G = 4 run | "
     << fmt("%.0f", wb["online_mean"].get<double>()) << " / "
     << fmt("%.0f", wb["online_max"].get<double>()) << " | - | - | - |\n\n"
     << "Reduction 100 Hz vs 6.67 Hz: " << pct(wb["reduction_100hz_vs_6p67hz_pct"]) << " (paper "
     << pct(pub.reduction_100hz_vs_6p67hz_pct)
     << "); INDI-identified vs 100 Hz: " << pct(wb["reduction_indi_vs_100hz_pct"]) << " (paper "
     << pct(pub.reduction_indi_vs_100hz_pct) << ").\n\n";

  md << "## Tightened pitch bounds (eq. 21 with the +-5 deg margin)\n\n"
     << "| wbar | B_a(1) (deg) | B_a(2) (deg) | bound at step 1 | bound at step 2 | steps with B_a "
        ">= 20 deg (infeasible without margin) | steps on the margin "
        "|\n|---|---|---|---|---|---|---|\n";
  const std::string p667 = "paper_" + fmt("%g", pub.wbar_6p67hz),
                    p100 = "paper_" + fmt("%g", pub.wbar_100hz);
  for (const std::string& k : {p667, std::string("nmpc_6p67hz"), p100, std::string("nmpc_100hz"),
                               std::string("indi_robust_nmpc"), std::string("residue_sup")}) {
    const json& t = summary["tightening"][k];
    md << "| " << k << " = " << fmt("%.0f", t["wbar"].get<double>()) << " | "
       << fmt("%.2f", t["B_a1_deg"].get<double>()) << " | "
       << fmt("%.2f", t["B_a2_deg"].get<double>()) << " | +-"
       << fmt("%.2f", t["steps"][0]["bound_deg"].get<double>()) << " | +-"
       << fmt("%.2f", t["steps"][1]["bound_deg"].get<double>()) << " | " << t["infeasible_steps"]
       << " of 15 | " << t["margin_steps"] << " of 15 |\n";
  }
  md << "\nPaper: wbar = " << fmt("%.0f", pub.wbar_6p67hz)
     << " gives B_a(1) = " << fmt("%.2f", pub.B_a1_6p67hz_deg) << " deg (+-"
     << fmt("%.2f", pub.bound1_6p67hz_deg)
     << " deg) and infeasible sets from step 2; wbar = " << fmt("%.0f", pub.wbar_100hz)
     << " gives B_a(2) = " << fmt("%.2f", pub.B_a2_100hz_deg) << " deg (+-"
     << fmt("%.2f", pub.bound2_100hz_deg) << " deg, widened to +-5 by the margin) and "
     << "infeasible sets after step 2.\n\n";

  md << "## Solver\n\n| scheme | solves | failures | mean iterations | median (ms) | p99 (ms) | "
        "max (ms) |\n|---|---|---|---|---|---|---|\n";
  for (const char* k : {"nmpc", "robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online",
                        "disturbance_aware_nmpc"}) {
    if (!summary["schemes"].contains(k)) continue;
    const json& r = summary["schemes"][k];
    if (!r.contains("nmpc")) continue;
    const json& n = r["nmpc"];
    md << "| " << k << " | " << n["solves"] << " | " << n["failures"] << " | "
       << fmt("%.2f", n["mean_iterations"].get<double>()) << " | "
       << fmt("%.2f", n["solve_ms_median"].get<double>()) << " | "
       << fmt("%.2f", n["solve_ms_p99"].get<double>()) << " | "
       << fmt("%.2f", n["solve_ms_max"].get<double>()) << " |\n";
  }
  md << "\nSolve times in a suite are measured with two worker processes sharing the machine; "
        "the solver's own figures are in docs/benchmarks.md.\n\n";
  md << "## INDI\n\n| run | residue sup (rad/s^2) | command saturation (share of ticks) | mean "
        "online wbar | max online wbar |\n|---|---|---|---|---|\n";
  for (const char* k : {"indi_robust_nmpc", "indi_robust_nmpc_online", "disturbance_aware_nmpc"}) {
    if (!summary["schemes"].contains(k)) continue;
    const json& r = summary["schemes"][k];
    md << "| " << k << " | " << fmt("%.0f", r.value("residue_alpha_sup", 0.0)) << " | "
       << fmt("%.3f", r.value("command_saturation_share", 0.0)) << " | "
       << fmt("%.0f", r.value("wbar_online_mean", 0.0)) << " | "
       << fmt("%.0f", r.value("wbar_online_max", 0.0)) << " |\n";
  }
  md << "\nFigures: fig1_deviations_6p67hz.png, fig2_nmpc_100hz.png, fig3_phase_portraits.png, "
        "fig4_time_histories.png, fig5_tightened_tubes.png, fig6_online.png, "
        "fig7_bounds_online_offline.png, fig8_online_tube.png.\n";
  return md.str();
}

std::string authority_report(const json& summary, const PublishedFigures& pub) {
  std::ostringstream md;
  md << "# Flap-effectiveness sweep\n\n`gustguard-sim --suite authority`: `c_lb` and `c_mb` "
        "scaled, G = "
     << summary["gust_mps"].get<double>()
     << " m/s. Peak-pitch reduction against the open loop of the same scale (the open loop "
     << "does not depend on the flap); wbar identified at 100 Hz from that scale's nominal NMPC "
        "run.\n\n"
     << table_header(
            "| scale | wbar (rad/s^2) | nominal NMPC | robust NMPC | INDI-coupled robust NMPC | "
            "INDI-coupled, online | disturbance-aware NMPC | prescient bound | INDI-coupled share "
            "of prescient | disturbance-aware share of prescient |",
            10);
  const auto cell = [](const json& r) {
    return pct(r["pitch_reduction_pct"]) + fmt(" (%.2f deg)", r["peak_pitch_deg"].get<double>());
  };
  for (const json& row : summary["rows"]) {
    std::string pres = "-", share = "-", share_da = "-";
    if (row.contains("prescient")) {
      const double pr = row["prescient"]["pitch_reduction_pct"];
      pres = pct(pr) + fmt(" (%.2f deg)", row["prescient"]["peak_pitch_deg"].get<double>());
      share =
          fmt("%.0f %%", 100.0 * row["indi_robust_nmpc"]["pitch_reduction_pct"].get<double>() / pr);
      share_da =
          fmt("%.0f %%",
              100.0 * row["disturbance_aware_nmpc"]["pitch_reduction_pct"].get<double>() / pr);
    }
    md << "| " << fmt("%g", row["scale"].get<double>()) << " | "
       << fmt("%.0f", row["wbar"].get<double>()) << " | " << cell(row["nmpc"]) << " | "
       << cell(row["robust_nmpc"]) << " | " << cell(row["indi_robust_nmpc"]) << " | "
       << cell(row["indi_robust_nmpc_online"]) << " | " << cell(row["disturbance_aware_nmpc"])
       << " | " << pres << " | " << share << " | " << share_da << " |\n";
  }
  const auto published = [&](const char* k) {
    const auto it = pub.reductions.find(k);
    return it == pub.reductions.end() ? std::string("-") : pct(it->second.pitch_pct);
  };
  md << "\nPaper, at the published flap effectiveness: nominal " << published("nmpc") << ", robust "
     << published("robust_nmpc") << ", INDI-coupled " << published("indi_robust_nmpc")
     << " peak-pitch reduction.\n";
  return md.str();
}

std::string gustmap_report(const json& summary, const SuiteOptions& o) {
  const double limit = summary["limit_deg"];
  const auto& schemes = summary["schemes"];
  const auto& freqs = summary["frequencies_hz"];
  const auto& amps = summary["amplitudes_mps"];
  const size_t ns = schemes.size();
  std::ostringstream md;
  md << "# Gust map\n\n`gustguard-sim --suite gustmap`: peak pitch over gust amplitude x frequency "
        "for every scheme (robust schemes with their scenario's wbar), and per frequency the "
        "largest "
        "1-cos amplitude each scheme keeps within +-"
     << limit << " deg (bisection to " << o.bisection_tol_mps << " m/s, up to "
     << o.bisection_max_mps << " m/s).\n\n"
     << "## Largest amplitude kept within +-" << limit << " deg (m/s)\n\n| frequency (Hz) |";
  for (const auto& sc : schemes) md << " " << sc.get<std::string>() << " |";
  md << " INDI-coupled margin over open loop |\n|---|";
  for (size_t i = 0; i <= ns; ++i) md << "---|";
  md << "\n";
  // largest_amplitude holds, per frequency, one entry per scheme.
  const auto& largest = summary["largest_amplitude"];
  for (size_t fi = 0; fi < freqs.size(); ++fi) {
    md << "| " << fmt("%g", freqs[fi].get<double>()) << " |";
    double ol_amp = 0, indi_amp = 0;
    for (size_t si = 0; si < ns; ++si) {
      const json& c = largest[fi * ns + si];
      const double lo = c["largest_amplitude_mps"];
      md << " " << fmt("%.2f", lo) << " |";
      if (c["scheme"] == "open_loop") ol_amp = lo;
      if (c["scheme"] == "indi_robust_nmpc") indi_amp = lo;
    }
    md << " " << fmt("%+.2f", indi_amp - ol_amp) << " |\n";
  }
  md << "\n## Peak pitch (deg) on the grid\n\n";
  size_t idx = 0;
  const auto& cells = summary["cells"];
  for (const auto& sc : schemes) {
    md << "### " << sc.get<std::string>() << "\n\n| f (Hz) \\ A (m/s) |";
    for (const auto& A : amps) md << " " << fmt("%g", A.get<double>()) << " |";
    md << "\n|---|";
    for (size_t i = 0; i < amps.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& f : freqs) {
      md << "| " << fmt("%g", f.get<double>()) << " |";
      for (size_t i = 0; i < amps.size(); ++i) {
        const double pk = cells[idx++]["peak_pitch_deg"];
        md << " " << fmt("%.1f", pk) << (pk > limit ? "*" : "") << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
  md << "`*`: beyond +-" << limit
     << " deg. Heat maps: gustmap_peak_pitch.png, gustmap_violation.png.\n";
  return md.str();
}

std::string bounds_report(const json& summary) {
  std::ostringstream md;
  md << "# Where the online bound differs from the offline one\n\n`gustguard-sim --suite bounds`: "
        "the INDI-coupled robust NMPC with the offline bound (its scenario's wbar) and with the "
        "online bound (eq. 16), one thing changed per row. Step-1 bound and slack from each run's "
        "trajectory, sample by sample; a constraint is active where the slack is positive or the "
        "predicted pitch is on its bound.\n\n"
     << table_header(
            "| variant | peak pitch offline / online (deg) | difference (deg) | LCO offline / "
            "online (deg) | max pitch difference (deg) | parts at (s) | rows with the step-1 "
            "bound different | max step-1 bound difference (deg) | rows active offline / "
            "online | rows different and active | mean online wbar | offline wbar | steps on "
            "the margin offline / at mean online |",
            13);
  for (const json& r : summary["rows"]) {
    const json& t = r["trajectories"];
    const double part = t["first_difference_s"];
    md << "| " << r["what"].get<std::string>() << " | "
       << fmt("%.3f", r["offline"]["peak_pitch_deg"].get<double>()) << " / "
       << fmt("%.3f", r["online"]["peak_pitch_deg"].get<double>()) << " | "
       << fmt("%+.4f", r["peak_pitch_difference_deg"].get<double>()) << " | "
       << fmt("%.4f", r["offline"]["lco_pitch_amplitude_deg"].get<double>()) << " / "
       << fmt("%.4f", r["online"]["lco_pitch_amplitude_deg"].get<double>()) << " | "
       << fmt("%.3g", t["max_pitch_difference_deg"].get<double>()) << " | "
       << (part < 0.0 ? std::string("never") : fmt("%.3f", part)) << " | "
       << t["rows_step1_bound_differs"] << " of " << t["rows"] << " | "
       << fmt("%.3f", t["max_step1_bound_difference_deg"].get<double>()) << " | "
       << t["rows_active_offline"] << " / " << t["rows_active_online"] << " | "
       << t["rows_differs_and_active"] << " | "
       << fmt("%.0f", r["online"].value("wbar_online_mean", 0.0)) << " | "
       << fmt("%.0f", r["tightening_offline"]["wbar"].get<double>()) << " | "
       << r["tightening_offline"]["margin_steps"] << " / "
       << r["tightening_online_mean"]["margin_steps"] << " |\n";
  }
  md << "\nA row can differ only where the step-1 bounds differ while a constraint is active; "
        "beyond step 1 both bounds sit on the margin in the steps counted in the last column.\n";
  return md.str();
}

}  // namespace gustguard::study::detail
