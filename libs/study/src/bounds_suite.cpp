// `--suite bounds`: where the online residue bound (eq. 16) and the offline one give different
// closed loops. The INDI-coupled robust NMPC runs twice per variant, offline (the scenario's
// wbar) and online, with one thing changed that could make the tightening bind: gust amplitude
// and frequency, the pitch limit, the margin, the soft-constraint penalty, the flap authority,
// the bound's window. Per pair: how far the trajectories part, and the step-1 tightened bound
// and the pitch slack of both, tick by tick, to say why.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "gustguard/study/suite.hpp"
#include "report.hpp"
#include "rows.hpp"
#include "runner.hpp"

namespace gustguard::study {

using nlohmann::json;
using scenario::Scenario;
using namespace detail;

namespace {

struct Variant {
  std::string label;  // also the parameter shown in the report
  std::string what;   // the dimension varied
  std::function<void(Scenario&)> apply;
};

std::vector<Variant> variants() {
  const auto gust = [](double A, double f) {
    return [A, f](Scenario& s) {
      s.gust.amplitude_mps = A;
      s.gust.frequency_hz = f;
    };
  };
  const auto limit = [](double lim, double margin) {
    return [lim, margin](Scenario& s) {
      s.controller.tightening.limit_deg = lim;
      s.controller.tightening.margin_deg = margin;
    };
  };
  const auto slack = [](double k) {
    return [k](Scenario& s) {
      s.controller.nmpc.slack_l1 *= k;
      s.controller.nmpc.slack_l2 *= k;
    };
  };
  const auto authority = [](double k) {
    return [k](Scenario& s) {
      s.parameter_overrides["c_lb"] = s.params.c_lb * k;
      s.parameter_overrides["c_mb"] = s.params.c_mb * k;
      scenario::resolve_parameters(s);
    };
  };
  const auto window = [](double w) { return [w](Scenario& s) { s.bound.window_s = w; }; };
  return {
      {"base", "the INDI-coupled scenarios as they are (G = 4 m/s, 2 Hz)", [](Scenario&) {}},
      {"G2", "gust amplitude 2 m/s", gust(2.0, 2.0)},
      {"G6", "gust amplitude 6 m/s", gust(6.0, 2.0)},
      {"f1", "gust frequency 1 Hz", gust(4.0, 1.0)},
      {"f4", "gust frequency 4 Hz", gust(4.0, 4.0)},
      {"limit15", "pitch limit 15 deg", limit(15.0, 5.0)},
      {"limit10", "pitch limit 10 deg", limit(10.0, 5.0)},
      {"margin2", "margin 2 deg", limit(20.0, 2.0)},
      {"margin0", "margin 0 deg", limit(20.0, 0.0)},
      {"limit10_margin0", "pitch limit 10 deg, margin 0 deg", limit(10.0, 0.0)},
      {"slack_x0.01", "slack penalties x0.01", slack(0.01)},
      {"slack_x100", "slack penalties x100", slack(100.0)},
      {"authority_x0.5", "flap effectiveness x0.5", authority(0.5)},
      {"authority_x3", "flap effectiveness x3", authority(3.0)},
      {"window0.05", "bound window 0.05 s", window(0.05)},
      {"window0.5", "bound window 0.5 s", window(0.5)},
      {"G6_limit10_margin0", "G = 6 m/s, pitch limit 10 deg, margin 0 deg",
       [](Scenario& s) {
         s.gust.amplitude_mps = 6.0;
         s.controller.tightening.limit_deg = 10.0;
         s.controller.tightening.margin_deg = 0.0;
       }},
  };
}

// The named columns of a run's trajectory.csv.
std::map<std::string, std::vector<double>> read_columns(const std::string& path,
                                                        const std::vector<std::string>& names) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("bounds suite: cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::istringstream hs(line);
    std::string c;
    while (std::getline(hs, c, ',')) header.push_back(c);
  }
  std::vector<int> idx;
  for (const std::string& n : names) {
    const auto it = std::find(header.begin(), header.end(), n);
    if (it == header.end())
      throw std::runtime_error("bounds suite: no column " + n + " in " + path);
    idx.push_back(static_cast<int>(it - header.begin()));
  }
  std::map<std::string, std::vector<double>> out;
  std::vector<std::string> cells;
  while (std::getline(in, line)) {
    cells.clear();
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    for (size_t j = 0; j < names.size(); ++j) {
      const size_t k = static_cast<size_t>(idx[j]);
      out[names[j]].push_back(k < cells.size() && !cells[k].empty() ? std::stod(cells[k]) : NAN);
    }
  }
  return out;
}

// Offline against online, sample by sample: where the pitch parts, where the step-1 bounds
// differ, where either run's constraint is active (slack, or the predicted pitch on its bound).
json compare_pair(const std::string& off_dir, const std::string& on_dir) {
  const std::vector<std::string> cols = {"t",          "alpha",   "alpha_pred_1", "alpha_lo_1",
                                         "alpha_hi_1", "slack_1", "wbar_used"};
  auto a = read_columns(off_dir + "/trajectory.csv", cols);
  auto b = read_columns(on_dir + "/trajectory.csv", cols);
  const size_t n = std::min(a["t"].size(), b["t"].size());
  constexpr double kOnBound = 1e-6;  // [rad] a predicted pitch this close to its bound is on it
  double max_dalpha = 0.0, first_part = -1.0, max_dbound = 0.0, max_bound_active = 0.0;
  long bound_differs = 0, active_off = 0, active_on = 0, both = 0, rows = 0;
  for (size_t i = 0; i < n; ++i) {
    const double da = std::fabs(a["alpha"][i] - b["alpha"][i]);
    max_dalpha = std::max(max_dalpha, da);
    if (da > 0.0 && first_part < 0.0) first_part = a["t"][i];
    if (std::isnan(a["alpha_hi_1"][i]) || std::isnan(b["alpha_hi_1"][i])) continue;
    ++rows;
    const auto active = [&](std::map<std::string, std::vector<double>>& r) {
      return r["slack_1"][i] > kOnBound ||
             std::fabs(r["alpha_pred_1"][i] - r["alpha_hi_1"][i]) < kOnBound ||
             std::fabs(r["alpha_pred_1"][i] - r["alpha_lo_1"][i]) < kOnBound;
    };
    const double db = std::max(std::fabs(a["alpha_hi_1"][i] - b["alpha_hi_1"][i]),
                               std::fabs(a["alpha_lo_1"][i] - b["alpha_lo_1"][i]));
    const bool differs = db > 1e-12, on_a = active(a), on_b = active(b);
    max_dbound = std::max(max_dbound, db);
    bound_differs += differs ? 1 : 0;
    active_off += on_a ? 1 : 0;
    active_on += on_b ? 1 : 0;
    if (differs && (on_a || on_b)) {
      ++both;
      max_bound_active = std::max(max_bound_active, db);
    }
  }
  return {{"max_pitch_difference_deg", model::rad2deg(max_dalpha)},
          {"first_difference_s", first_part},
          {"rows", rows},
          {"rows_step1_bound_differs", bound_differs},
          {"max_step1_bound_difference_deg", model::rad2deg(max_dbound)},
          {"rows_active_offline", active_off},
          {"rows_active_online", active_on},
          {"rows_differs_and_active", both},
          {"max_step1_bound_difference_where_active_deg", model::rad2deg(max_bound_active)}};
}

}  // namespace

nlohmann::json run_bounds_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, true);
  const BaseScenarios& base = ctx.base;
  const double D = o.duration_s;
  const std::vector<Variant> vs = variants();
  std::vector<Case> cases;
  for (const Variant& v : vs) {
    for (const bool online : {false, true}) {
      const std::string label = std::string(online ? "online_" : "offline_") + v.label;
      Scenario s = online ? base.indi_robust_nmpc_online : base.indi_robust_nmpc;
      s = variant(s, label, s.gust.amplitude_mps, D);
      v.apply(s);
      // The open loop the reductions are taken against has the same gust and flap.
      cases.push_back({label, s, false, true});
    }
    Scenario ol =
        variant(base.open_loop, "open_loop_" + v.label, base.open_loop.gust.amplitude_mps, D);
    v.apply(ol);
    cases.push_back({"open_loop_" + v.label, ol, false, false});
  }
  log("bounds suite: " + std::to_string(cases.size()) + " runs");
  const std::vector<json> r = run_cases(cases, o, ctx.run.runs, log, "bounds");
  json rows = json::array();
  for (size_t i = 0; i < vs.size(); ++i) {
    const json& off = r[3 * i]["summary"];
    const json& on = r[3 * i + 1]["summary"];
    const json& ol = r[3 * i + 2]["summary"];
    json row = {{"variant", vs[i].label},
                {"what", vs[i].what},
                {"offline", scheme_row(off, ol)},
                {"online", scheme_row(on, ol)},
                {"peak_pitch_difference_deg",
                 on["peak_pitch_deg"].get<double>() - off["peak_pitch_deg"].get<double>()},
                {"lco_difference_deg", on["lco_pitch_amplitude_deg"].get<double>() -
                                           off["lco_pitch_amplitude_deg"].get<double>()}};
    row["trajectories"] = compare_pair(ctx.run.runs + "/" + cases[3 * i].label,
                                       ctx.run.runs + "/" + cases[3 * i + 1].label);
    Scenario s = cases[3 * i].s;
    row["tightening_offline"] = tightening_table(s.controller.wbar, s);
    row["tightening_online_mean"] = tightening_table(on.value("wbar_online_mean", 0.0), s);
    rows.push_back(row);
  }
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "bounds"}, {"duration_s", D}, {"rows", rows}, {"wall_s", wall}};
  write_outputs(o, "bounds", summary,
                variant(base.indi_robust_nmpc_online, "bounds_suite",
                        base.indi_robust_nmpc_online.gust.amplitude_mps, D),
                wall, ctx.run.start, bounds_report(summary), log);
  return summary;
}

}  // namespace gustguard::study
