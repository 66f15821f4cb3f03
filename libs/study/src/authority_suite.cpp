// `--suite authority`: flap effectiveness, c_lb and c_mb scaled. At each scale the 100 Hz bound
// is identified again from that scale's nominal NMPC run at G (the paper's own procedure,
// reduced to the comparison gust), then the robust schemes use it.
#include "gustguard/bound/identification.hpp"
#include "gustguard/study/suite.hpp"
#include "published.hpp"
#include "report.hpp"
#include "rows.hpp"
#include "runner.hpp"

namespace gustguard::study {

using nlohmann::json;
using scenario::Scenario;
using namespace detail;

nlohmann::json run_authority_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, true);
  const BaseScenarios& base = ctx.base;
  const std::string& runs = ctx.run.runs;
  const double D = o.duration_s, G = o.gust_mps;
  auto scaled = [](Scenario s, double k) {
    s.parameter_overrides["c_lb"] = s.params.c_lb * k;
    s.parameter_overrides["c_mb"] = s.params.c_mb * k;
    scenario::resolve_parameters(s);
    return s;
  };
  std::vector<Case> a;
  std::vector<Job> extra;
  for (double k : o.authority_scales) {
    const std::string ks = fmt("x%g", k);
    a.push_back({"open_loop_" + ks, scaled(variant(base.open_loop, "open_loop_" + ks, G, D), k),
                 false, false});
    a.push_back(
        {"nmpc_" + ks, scaled(variant(base.nmpc_100hz, "nmpc_" + ks, G, D), k), true, false});
    a.push_back(
        {"indi_robust_nmpc_online_" + ks,
         scaled(variant(base.indi_robust_nmpc_online, "indi_robust_nmpc_online_" + ks, G, D), k),
         false, false});
    if (o.prescient)
      extra.push_back(prescient_job(scaled(variant(base.open_loop, "prescient_" + ks, G, D), k),
                                    model::kAlpha));
  }
  log("authority suite: open loop, nominal NMPC, online INDI-coupled, "
      "prescient bound");
  const std::vector<json> ra = run_cases(a, o, runs, log, "authority", std::move(extra));
  std::vector<Case> b;
  std::vector<double> wbar;
  const double l = base.nmpc_100hz.controller.tightening.lipschitz;
  for (size_t i = 0; i < o.authority_scales.size(); ++i) {
    const double k = o.authority_scales[i];
    const std::string ks = fmt("x%g", k);
    wbar.push_back(bound::identify_wbar(deviations_of(ra[3 * i + 1]), l).wbar);
    Scenario r = scaled(variant(base.robust_nmpc, "robust_nmpc_" + ks, G, D), k);
    r.controller.wbar = wbar.back();
    b.push_back({"robust_nmpc_" + ks, r, false, false});
    Scenario n = scaled(variant(base.indi_robust_nmpc, "indi_robust_nmpc_" + ks, G, D), k);
    n.controller.wbar = wbar.back();
    b.push_back({"indi_robust_nmpc_" + ks, n, false, false});
    Scenario d =
        scaled(variant(base.disturbance_aware_nmpc, "disturbance_aware_nmpc_" + ks, G, D), k);
    d.controller.wbar = wbar.back();
    b.push_back({"disturbance_aware_nmpc_" + ks, d, false, false});
  }
  const std::vector<json> rb = run_cases(b, o, runs, log, "authority, robust");
  json rows = json::array();
  const size_t np = o.authority_scales.size();
  for (size_t i = 0; i < np; ++i) {
    const json ols = ra[3 * i]["summary"];
    json row = {{"scale", o.authority_scales[i]},
                {"wbar", wbar[i]},
                {"open_loop", scheme_row(ols, ols)},
                {"nmpc", scheme_row(ra[3 * i + 1]["summary"], ols)},
                {"robust_nmpc", scheme_row(rb[3 * i]["summary"], ols)},
                {"indi_robust_nmpc", scheme_row(rb[3 * i + 1]["summary"], ols)},
                {"disturbance_aware_nmpc", scheme_row(rb[3 * i + 2]["summary"], ols)},
                {"indi_robust_nmpc_online", scheme_row(ra[3 * i + 2]["summary"], ols)}};
    if (o.prescient) {
      row["prescient"] =
          prescient_json(prescient_from(ra[3 * np + i]), ols["peak_pitch_deg"], true);
    }
    rows.push_back(row);
  }
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "authority"}, {"gust_mps", G}, {"rows", rows}, {"wall_s", wall}};
  write_outputs(o, "authority", summary, variant(base.indi_robust_nmpc, "authority_suite", G, D),
                wall, ctx.run.start, authority_report(summary, ctx.published), log);
  return summary;
}

}  // namespace gustguard::study
