// `--suite paper`: Zhang & Wang's sections 5.1-5.4 end to end, with the prescient bound beside
// them.
#include <map>

#include "gustguard/bound/identification.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/study/suite.hpp"
#include "published.hpp"
#include "report.hpp"
#include "rows.hpp"
#include "runner.hpp"

namespace gustguard::study {

using model::rad2deg;
using nlohmann::json;
using scenario::Scenario;
using namespace detail;

namespace {

json identification_json(const bound::Identification& id) {
  return {{"deviations", id.used},
          {"worst_tick", id.worst.tick},
          {"worst_step", id.worst.step},
          {"worst_deviation_deg", rad2deg(id.worst.deviation)}};
}

}  // namespace

nlohmann::json run_paper_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, true);
  const BaseScenarios& base = ctx.base;
  const std::string& runs = ctx.run.runs;
  const double D = o.duration_s, G = o.gust_mps;

  // 1. Offline identification for nominal NMPC (5.1 at 6.67 Hz, 5.2 at 100 Hz), the open loop,
  //    and the prescient bound, all independent.
  std::vector<Case> a;
  a.push_back({"open_loop", variant(base.open_loop, "open_loop", G, D), false, true});
  for (double g : o.identification_gusts) {
    const std::string gs = fmt("%g", g);
    a.push_back(
        {"nmpc_6p67hz_g" + gs, variant(base.nmpc_6p67hz, "nmpc_6p67hz_g" + gs, g, D), true, true});
    a.push_back(
        {"nmpc_100hz_g" + gs, variant(base.nmpc_100hz, "nmpc_100hz_g" + gs, g, D), true, true});
  }
  std::vector<Job> extra;
  const Scenario pres = variant(base.open_loop, "prescient", G, D);
  if (o.prescient) {
    extra.push_back(prescient_job(pres, model::kAlpha));
    extra.push_back(prescient_job(pres, model::kH));
  }
  log("paper suite: identification runs, open loop" +
      std::string(o.prescient ? ", prescient bound" : ""));
  const std::vector<json> ra = run_cases(a, o, runs, log, "identification", std::move(extra));

  std::map<std::string, json> by_label;
  for (size_t i = 0; i < a.size(); ++i) by_label[a[i].label] = ra[i];
  std::vector<bound::PitchDeviation> dev667, dev100;
  for (double g : o.identification_gusts) {
    const std::string gs = fmt("%g", g);
    for (const auto& d : deviations_of(by_label["nmpc_6p67hz_g" + gs])) dev667.push_back(d);
    for (const auto& d : deviations_of(by_label["nmpc_100hz_g" + gs])) dev100.push_back(d);
  }
  const double l = base.nmpc_100hz.controller.tightening.lipschitz;
  const bound::Identification id667 = bound::identify_wbar(dev667, l);
  const bound::Identification id100 = bound::identify_wbar(dev100, l);
  log(fmt("identified wbar: %.0f rad/s^2 with plans applied over 15 ticks, ", id667.wbar) +
      fmt("%.0f rad/s^2 at 100 Hz", id100.wbar));

  // 2. The G = 4 comparison (5.3) with the 100 Hz bound, and the INDI-coupled runs over every
  //    gust for INDI's own identification (5.4), and the online bound.
  const std::string gs4 = fmt("%g", G);
  std::vector<Case> b;
  Scenario r = variant(base.robust_nmpc, "robust_nmpc", G, D);
  r.controller.wbar = id100.wbar;
  b.push_back({"robust_nmpc", r, true, true});
  for (double g : o.identification_gusts) {
    Scenario s = variant(base.indi_robust_nmpc, "indi_robust_nmpc_g" + fmt("%g", g), g, D);
    s.controller.wbar = id100.wbar;
    b.push_back({g == G ? "indi_robust_nmpc" : "indi_robust_nmpc_g" + fmt("%g", g), s, true, true});
  }
  b.push_back({"indi_robust_nmpc_online",
               variant(base.indi_robust_nmpc_online, "indi_robust_nmpc_online", G, D), true, true});
  log("paper suite: robust schemes with wbar = " + fmt("%.0f", id100.wbar));
  const std::vector<json> rb = run_cases(b, o, runs, log, "robust schemes");
  for (size_t i = 0; i < b.size(); ++i) by_label[b[i].label] = rb[i];

  std::vector<bound::PitchDeviation> dev_indi;
  double residue_sup = 0.0;
  for (size_t i = 1; i + 1 < b.size(); ++i) {
    for (const auto& d : deviations_of(rb[i])) dev_indi.push_back(d);
    residue_sup = std::max(residue_sup, rb[i]["summary"]["residue_alpha_sup"].get<double>());
  }
  const bound::Identification id_indi = bound::identify_wbar(dev_indi, l);
  log(fmt("INDI-coupled: identified wbar %.0f rad/s^2, ", id_indi.wbar) +
      fmt("residue supremum %.0f rad/s^2", residue_sup));

  // 3. INDI-coupled robust NMPC with INDI's own offline residue bound (eq. 15), an extra row.
  std::vector<Case> c;
  Scenario rs = variant(base.indi_robust_nmpc, "indi_robust_nmpc_residue_bound", G, D);
  rs.controller.wbar = residue_sup;
  c.push_back({"indi_robust_nmpc_residue_bound", rs, true, true});
  Scenario ri = variant(base.indi_robust_nmpc, "indi_robust_nmpc_identified_bound", G, D);
  ri.controller.wbar = id_indi.wbar;
  c.push_back({"indi_robust_nmpc_identified_bound", ri, true, true});
  // 4. Beyond the paper: the disturbance-aware NMPC with the INDI-coupled scheme's bound.
  Scenario da = variant(base.disturbance_aware_nmpc, "disturbance_aware_nmpc", G, D);
  da.controller.wbar = id100.wbar;
  c.push_back({"disturbance_aware_nmpc", da, true, true});
  const std::vector<json> rc = run_cases(c, o, runs, log, "INDI offline bounds, disturbance-aware");
  for (size_t i = 0; i < c.size(); ++i) by_label[c[i].label] = rc[i];

  // Summary.
  const json ols = by_label["open_loop"]["summary"];
  json schemes;
  schemes["open_loop"] = scheme_row(ols, ols);
  schemes["nmpc"] = scheme_row(by_label["nmpc_100hz_g" + gs4]["summary"], ols);
  schemes["nmpc_6p67hz"] = scheme_row(by_label["nmpc_6p67hz_g" + gs4]["summary"], ols);
  for (const char* k : {"robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online",
                        "indi_robust_nmpc_residue_bound", "indi_robust_nmpc_identified_bound",
                        "disturbance_aware_nmpc"}) {
    schemes[k] = scheme_row(by_label[k]["summary"], ols);
  }
  json summary = {{"suite", "paper"},
                  {"gust_mps", G},
                  {"duration_s", D},
                  {"lipschitz", l},
                  {"step_s", base.nmpc_100hz.controller.nmpc.step_s},
                  {"schemes", schemes}};
  const json& online_run = by_label["indi_robust_nmpc_online"]["summary"];
  summary["wbar"] = {
      {"nmpc_6p67hz", id667.wbar},
      {"nmpc_100hz", id100.wbar},
      {"indi_robust_nmpc", id_indi.wbar},
      {"residue_sup", residue_sup},
      {"online_mean", online_run["wbar_online_mean"].get<double>()},
      {"online_max", online_run["wbar_online_max"]},
      {"reduction_100hz_vs_6p67hz_pct", 100.0 * (1.0 - id100.wbar / id667.wbar)},
      {"reduction_indi_vs_100hz_pct", 100.0 * (1.0 - id_indi.wbar / id100.wbar)},
      {"paper",
       {{"nmpc_6p67hz", ctx.published.wbar_6p67hz},
        {"nmpc_100hz", ctx.published.wbar_100hz},
        {"indi_robust_nmpc", ctx.published.wbar_indi},
        {"reduction_indi_vs_100hz_pct", ctx.published.reduction_indi_vs_100hz_pct}}}};
  summary["identification"] = {{"nmpc_6p67hz", identification_json(id667)},
                               {"nmpc_100hz", identification_json(id100)},
                               {"indi_robust_nmpc", identification_json(id_indi)}};
  summary["tightening"] = {{"nmpc_6p67hz", tightening_table(id667.wbar, base.nmpc_100hz)},
                           {"nmpc_100hz", tightening_table(id100.wbar, base.nmpc_100hz)},
                           {"indi_robust_nmpc", tightening_table(id_indi.wbar, base.nmpc_100hz)},
                           {"residue_sup", tightening_table(residue_sup, base.nmpc_100hz)},
                           {"paper_" + fmt("%g", ctx.published.wbar_6p67hz),
                            tightening_table(ctx.published.wbar_6p67hz, base.nmpc_100hz)},
                           {"paper_" + fmt("%g", ctx.published.wbar_100hz),
                            tightening_table(ctx.published.wbar_100hz, base.nmpc_100hz)}};
  if (o.prescient) {
    const PrescientResult pp = prescient_from(ra[a.size()]), ph = prescient_from(ra[a.size() + 1]);
    json pj = prescient_json(pp, ols["peak_pitch_deg"], true);
    const json hj = prescient_json(ph, ols["peak_plunge_m"], false);
    pj["peak_plunge_m"] = hj["peak_plunge_m"];
    pj["plunge_reduction_pct"] = hj["plunge_reduction_pct"];
    pj["plunge_beta_c"] = hj["beta_c"];
    pj["note"] =
        "best local optimum of a non-convex min-max problem from several starts: an upper bound of "
        "the true limit";
    summary["prescient"] = pj;
    for (auto& [name, row] : summary["schemes"].items()) {
      if (name == "open_loop") continue;
      row["share_of_prescient_pitch_reduction"] =
          row["pitch_reduction_pct"].get<double>() / pj["pitch_reduction_pct"].get<double>();
      row["share_of_prescient_plunge_reduction"] =
          row["plunge_reduction_pct"].get<double>() / pj["plunge_reduction_pct"].get<double>();
    }
  }
  const double wall = ctx.run.elapsed_s();
  summary["wall_s"] = wall;
  write_outputs(o, "paper", summary, variant(base.indi_robust_nmpc, "paper_suite", G, D), wall,
                ctx.run.start,
                paper_report(summary, o, base.open_loop.gust.frequency_hz, ctx.published), log);
  return summary;
}

}  // namespace gustguard::study
