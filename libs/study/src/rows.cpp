#include "rows.hpp"

#include <algorithm>

#include "gustguard/bound/identification.hpp"
#include "gustguard/model/types.hpp"
#include "runner.hpp"

namespace gustguard::study::detail {

using model::rad2deg;
using nlohmann::json;

json scheme_row(const json& summary, const json& ol) {
  const double ph = summary["peak_plunge_m"], pp = summary["peak_pitch_deg"];
  const double oh = ol["peak_plunge_m"], op = ol["peak_pitch_deg"];
  json r = {{"peak_plunge_m", ph},
            {"peak_pitch_deg", pp},
            {"plunge_reduction_pct", 100.0 * (oh - ph) / oh},
            {"pitch_reduction_pct", 100.0 * (op - pp) / op},
            {"lco_pitch_amplitude_deg", summary["lco_pitch_amplitude_deg"]},
            {"time_above_20deg_s", summary["time_above_20deg_s"]}};
  for (const char* k :
       {"nmpc", "residue_alpha_sup", "wbar_online_mean", "wbar_online_max",
        "command_saturation_share", "max_slack_deg", "fallback_ticks", "wbar_offline"}) {
    if (summary.contains(k)) r[k] = summary[k];
  }
  return r;
}

json tightening_table(double wbar, const scenario::Scenario& s) {
  const auto& t = s.controller.tightening;
  json steps = json::array();
  int infeasible = 0, margin = 0;
  for (int i = 1; i <= s.controller.nmpc.horizon_steps; ++i) {
    const double B =
        rad2deg(bound::deviation_bound(wbar, t.lipschitz, i * s.controller.nmpc.step_s));
    const double b = std::max(t.margin_deg, t.limit_deg - B);
    infeasible += B >= t.limit_deg ? 1 : 0;
    margin += (t.limit_deg - B) < t.margin_deg ? 1 : 0;
    steps.push_back({{"step", i}, {"B_a_deg", B}, {"bound_deg", b}});
  }
  return {{"wbar", wbar},
          {"steps", steps},
          {"infeasible_steps", infeasible},
          {"margin_steps", margin},
          {"B_a1_deg", steps[0]["B_a_deg"]},
          {"B_a2_deg", steps.size() > 1 ? steps[1]["B_a_deg"] : json(nullptr)}};
}

json prescient_json(const PrescientResult& r, double ol_peak, bool pitch) {
  const double peak = pitch ? r.peak_deg_or_mm : r.peak;
  json j = prescient_fields(r);
  j[pitch ? "peak_pitch_deg" : "peak_plunge_m"] = peak;
  j[pitch ? "pitch_reduction_pct" : "plunge_reduction_pct"] = 100.0 * (ol_peak - peak) / ol_peak;
  return j;
}

}  // namespace gustguard::study::detail
