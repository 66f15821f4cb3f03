#include "gustguard/study/suite.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "gustguard/bound/identification.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/study/pool.hpp"
#include "gustguard/study/prescient.hpp"

namespace gustguard::study {
namespace {

namespace fs = std::filesystem;
using model::rad2deg;
using nlohmann::json;
using scenario::Scenario;

// The paper's figures (Zhang & Wang, IFASD 2024), for the report's side-by-side tables.
struct PaperRow {
  const char* scheme;
  double plunge_pct, pitch_pct;
};
constexpr PaperRow kPaper[] = {{"nmpc", -17.14, 6.54},
                               {"robust_nmpc", 11.23, 19.72},
                               {"indi_robust_nmpc", 20.69, 33.70},
                               {"indi_robust_nmpc_online", 20.69, 33.70}};
constexpr double kPaperOpenLoopPeakDeg = 24.43;
constexpr double kPaperWbar667 = 3500, kPaperWbar100 = 1200, kPaperWbarIndi = 220;

// One closed-loop (or open-loop) run made by a suite.
struct Case {
  std::string label;
  Scenario s;
  bool deviations = false;  // collect predicted-vs-real pitch deviations
  bool keep_trajectory = true;
};

Scenario load_base(const SuiteOptions& o, const std::string& name) {
  return scenario::load_scenario(o.scenarios_dir + "/" + name + ".yaml");
}

Scenario variant(Scenario s, const std::string& name, double G, double duration_s) {
  s.name = name;
  s.gust.amplitude_mps = G;
  s.duration_s = duration_s;
  return s;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Runs one case in this process: the trajectory (written to runs/<label>/ when asked), the
// summary, and the deviations of every plan over the steps it was applied.
json run_case(const Case& c, const std::string& runs_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<scheme::ControlScheme> sch = scheme::make_scheme(c.s);
  const sim::Trajectory tr = sim::run(c.s, sch.get());
  json summary = sim::summary_json(c.s, tr);
  sch->summarize(&summary);
  summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json out = {{"label", c.label}, {"summary", summary}};
  const auto* staged = dynamic_cast<const scheme::StagedScheme*>(sch.get());
  std::vector<bound::PitchDeviation> devs;
  if (c.deviations && staged != nullptr) {
    const long per_tick = std::lround(c.s.controller.control_period_s / c.s.dt_s);
    bound::DeviationCollector col(c.s.controller.nmpc.step_s, c.s.controller.nmpc_period_ticks);
    const int ca = tr.column("alpha");
    size_t p = 0;
    const auto& preds = staged->predictions();
    for (long k = 0; k * per_tick < static_cast<long>(tr.rows.size()); ++k) {
      col.add_measurement(k, tr.rows[static_cast<size_t>(k * per_tick)][ca]);
      while (p < preds.size() && preds[p].tick == k) {
        col.add_plan(k, preds[p].alpha.data() + 1, preds[p].horizon);
        ++p;
      }
    }
    devs = col.deviations();
    json d = json::array();
    for (const auto& v : devs) d.push_back({v.tick, v.step, v.tau_s, v.deviation});
    out["deviations"] = d;
  }
  if (c.keep_trajectory && !runs_dir.empty()) {
    const std::string dir = runs_dir + "/" + c.label;
    fs::create_directories(dir);
    sim::write_trajectory_csv(tr, dir + "/trajectory.csv");
    sim::write_json(summary, dir + "/summary.json");
    if (!devs.empty()) {
      std::ofstream f(dir + "/deviations.csv");
      f << "tick,t,step,tau_s,deviation_rad\n";
      for (const auto& v : devs) {
        f << v.tick << "," << (v.tick + v.step) * c.s.controller.control_period_s << "," << v.step
          << "," << v.tau_s << "," << v.deviation << "\n";
      }
    }
  }
  return out;
}

std::vector<bound::PitchDeviation> deviations_of(const json& r) {
  std::vector<bound::PitchDeviation> v;
  if (!r.contains("deviations")) return v;
  for (const auto& d : r["deviations"]) {
    v.push_back({d[0].get<long>(), d[1].get<int>(), d[2].get<double>(), d[3].get<double>()});
  }
  return v;
}

void check(const json& r) {
  if (r.contains("error")) throw std::runtime_error(r["error"].get<std::string>());
}

std::vector<json> run_cases(const std::vector<Case>& cases, const SuiteOptions& o,
                            const std::string& runs_dir, const Log& log, const std::string& phase,
                            std::vector<Job> extra = {}) {
  std::vector<Job> jobs;
  for (const Case& c : cases) {
    jobs.push_back({c.label + " (" + c.s.controller.scheme +
                        ", G = " + fmt("%.2g", c.s.gust.amplitude_mps) + " m/s)",
                    [c, runs_dir] { return run_case(c, runs_dir); }});
  }
  for (Job& j : extra) jobs.push_back(std::move(j));
  auto res = run_jobs(jobs, o.workers, [&](int done, int total, const std::string& label) {
    log(fmt("[%3.0f%%] ", 100.0 * done / total) + phase + ": " + label);
  });
  for (const json& r : res) check(r);
  return res;
}

// eq. 21 with the margin: the tightened bound at steps 1..N, and how many steps fall into an
// infeasible set (B_a(i) >= the nominal limit: without the margin the interval would be empty).
json tightening_table(double wbar, const Scenario& s) {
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

json prescient_json(const PrescientResult& r, double ol_peak, bool pitch) {
  return {{pitch ? "peak_pitch_deg" : "peak_plunge_m", pitch ? r.peak_deg_or_mm : r.peak},
          {pitch ? "pitch_reduction_pct" : "plunge_reduction_pct",
           100.0 * (ol_peak - (pitch ? r.peak_deg_or_mm : r.peak)) / ol_peak},
          {"best_start", r.best_start},
          {"starts", r.starts},
          {"converged_starts", r.converged_starts},
          {"wall_s", r.wall_s},
          {"beta_c", r.beta_c},
          {"control_step_s", r.control_step_s}};
}

Job prescient_job(const Scenario& s, int state) {
  return {std::string("prescient bound, ") + (state == model::kAlpha ? "pitch" : "plunge") +
              ", G = " + fmt("%.2g", s.gust.amplitude_mps) + " m/s",
          [s, state] {
            PrescientOptions po;
            po.state_index = state;
            const PrescientResult r = prescient_bound(s.params, s.gust, s.initial_state, po);
            json j = {{"peak", r.peak},
                      {"peak_deg_or_mm", r.peak_deg_or_mm},
                      {"best_start", r.best_start},
                      {"starts", r.starts},
                      {"converged_starts", r.converged_starts},
                      {"wall_s", r.wall_s},
                      {"beta_c", r.beta_c},
                      {"control_step_s", r.control_step_s},
                      {"start_peaks", r.start_peaks}};
            return j;
          }};
}

PrescientResult prescient_from(const json& j) {
  PrescientResult r;
  r.peak = j["peak"];
  r.peak_deg_or_mm = j["peak_deg_or_mm"];
  r.best_start = j["best_start"];
  r.starts = j["starts"];
  r.converged_starts = j["converged_starts"];
  r.wall_s = j["wall_s"];
  r.beta_c = j["beta_c"].get<std::vector<double>>();
  r.control_step_s = j["control_step_s"];
  return r;
}

json manifest(const SuiteOptions& o, const std::string& suite, const Scenario& base, double wall_s,
              const std::string& start) {
  json m = sim::manifest_json(base, wall_s, start);
  m["runner"] = "gustguard-sim --suite " + suite;
  m["suite"] = {{"name", suite},
                {"quick", o.quick},
                {"workers", o.workers},
                {"duration_s", o.duration_s},
                {"identification_gusts", o.identification_gusts},
                {"gust_mps", o.gust_mps},
                {"scenarios_dir", o.scenarios_dir}};
  return m;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

void make_figures(const SuiteOptions& o, const std::string& suite, const Log& log) {
  if (!o.figures) return;
  const std::string cmd = std::string("/usr/bin/python3 '") + GUSTGUARD_SOURCE_DIR +
                          "/tools/plot_suite.py' --suite " + suite + " '" + o.out_dir + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) log("figures: tools/plot_suite.py failed (exit " + std::to_string(rc) + ")");
}

// Every suite's outputs: summary.json, manifest.json (from `base`), report.md, the figures.
void write_outputs(const SuiteOptions& o, const std::string& suite, const json& summary,
                   const Scenario& base, double wall_s, const std::string& start,
                   const std::string& report, const Log& log) {
  sim::write_json(summary, o.out_dir + "/summary.json");
  sim::write_json(manifest(o, suite, base, wall_s, start), o.out_dir + "/manifest.json");
  write_text(o.out_dir + "/report.md", report);
  make_figures(o, suite, log);
}

std::string pct(double v) { return fmt("%.2f %%", v); }

}  // namespace

// ---------------------------------------------------------------------------------------------
nlohmann::json run_paper_suite(const SuiteOptions& o, const Log& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string start = sim::now_iso8601();
  const std::string runs = o.out_dir + "/runs";
  fs::create_directories(runs);
  const double D = o.duration_s, G = o.gust_mps;

  const Scenario ol = load_base(o, "openloop_g4"), n100 = load_base(o, "nmpc_100hz_g4"),
                 n667 = load_base(o, "nmpc_6p67hz_g4"), rob = load_base(o, "robust_nmpc_g4"),
                 indi = load_base(o, "indi_robust_nmpc_g4"),
                 online = load_base(o, "indi_robust_nmpc_online_g4");

  // 1. Offline identification for nominal NMPC (5.1 at 6.67 Hz, 5.2 at 100 Hz), the open loop,
  //    and the prescient bound, all independent.
  std::vector<Case> a;
  a.push_back({"open_loop", variant(ol, "open_loop", G, D), false, true});
  for (double g : o.identification_gusts) {
    const std::string gs = fmt("%g", g);
    a.push_back({"nmpc_6p67hz_g" + gs, variant(n667, "nmpc_6p67hz_g" + gs, g, D), true, true});
    a.push_back({"nmpc_100hz_g" + gs, variant(n100, "nmpc_100hz_g" + gs, g, D), true, true});
  }
  std::vector<Job> extra;
  const Scenario pres = variant(ol, "prescient", G, D);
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
  const double l = n100.controller.tightening.lipschitz;
  const bound::Identification id667 = bound::identify_wbar(dev667, l);
  const bound::Identification id100 = bound::identify_wbar(dev100, l);
  log(fmt("identified wbar: %.0f rad/s^2 with plans applied over 15 ticks, ", id667.wbar) +
      fmt("%.0f rad/s^2 at 100 Hz", id100.wbar));

  // 2. The G = 4 comparison (5.3) with the 100 Hz bound, and the INDI-coupled runs over every
  //    gust for INDI's own identification (5.4), and the online bound.
  const std::string gs4 = fmt("%g", G);
  std::vector<Case> b;
  Scenario r = variant(rob, "robust_nmpc", G, D);
  r.controller.wbar = id100.wbar;
  b.push_back({"robust_nmpc", r, true, true});
  for (double g : o.identification_gusts) {
    Scenario s = variant(indi, "indi_robust_nmpc_g" + fmt("%g", g), g, D);
    s.controller.wbar = id100.wbar;
    b.push_back({g == G ? "indi_robust_nmpc" : "indi_robust_nmpc_g" + fmt("%g", g), s, true, true});
  }
  b.push_back(
      {"indi_robust_nmpc_online", variant(online, "indi_robust_nmpc_online", G, D), true, true});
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
  Scenario rs = variant(indi, "indi_robust_nmpc_residue_bound", G, D);
  rs.controller.wbar = residue_sup;
  c.push_back({"indi_robust_nmpc_residue_bound", rs, true, true});
  Scenario ri = variant(indi, "indi_robust_nmpc_identified_bound", G, D);
  ri.controller.wbar = id_indi.wbar;
  c.push_back({"indi_robust_nmpc_identified_bound", ri, true, true});
  const std::vector<json> rc = run_cases(c, o, runs, log, "INDI offline bounds");
  for (size_t i = 0; i < c.size(); ++i) by_label[c[i].label] = rc[i];

  // Summary.
  const json ols = by_label["open_loop"]["summary"];
  json schemes;
  schemes["open_loop"] = scheme_row(ols, ols);
  schemes["nmpc"] = scheme_row(by_label["nmpc_100hz_g" + gs4]["summary"], ols);
  schemes["nmpc_6p67hz"] = scheme_row(by_label["nmpc_6p67hz_g" + gs4]["summary"], ols);
  for (const char* k : {"robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online",
                        "indi_robust_nmpc_residue_bound", "indi_robust_nmpc_identified_bound"}) {
    schemes[k] = scheme_row(by_label[k]["summary"], ols);
  }
  json summary = {{"suite", "paper"},
                  {"gust_mps", G},
                  {"duration_s", D},
                  {"lipschitz", l},
                  {"step_s", n100.controller.nmpc.step_s},
                  {"schemes", schemes}};
  const double online_mean = by_label["indi_robust_nmpc_online"]["summary"]["wbar_online_mean"];
  summary["wbar"] = {
      {"nmpc_6p67hz", id667.wbar},
      {"nmpc_100hz", id100.wbar},
      {"indi_robust_nmpc", id_indi.wbar},
      {"residue_sup", residue_sup},
      {"online_mean", online_mean},
      {"online_max", by_label["indi_robust_nmpc_online"]["summary"]["wbar_online_max"]},
      {"reduction_100hz_vs_6p67hz_pct", 100.0 * (1.0 - id100.wbar / id667.wbar)},
      {"reduction_indi_vs_100hz_pct", 100.0 * (1.0 - id_indi.wbar / id100.wbar)},
      {"paper",
       {{"nmpc_6p67hz", kPaperWbar667},
        {"nmpc_100hz", kPaperWbar100},
        {"indi_robust_nmpc", kPaperWbarIndi},
        {"reduction_indi_vs_100hz_pct", 81.67}}}};
  summary["identification"] = {{"nmpc_6p67hz",
                                {{"deviations", id667.used},
                                 {"worst_tick", id667.worst.tick},
                                 {"worst_step", id667.worst.step},
                                 {"worst_deviation_deg", rad2deg(id667.worst.deviation)}}},
                               {"nmpc_100hz",
                                {{"deviations", id100.used},
                                 {"worst_tick", id100.worst.tick},
                                 {"worst_step", id100.worst.step},
                                 {"worst_deviation_deg", rad2deg(id100.worst.deviation)}}},
                               {"indi_robust_nmpc",
                                {{"deviations", id_indi.used},
                                 {"worst_tick", id_indi.worst.tick},
                                 {"worst_step", id_indi.worst.step},
                                 {"worst_deviation_deg", rad2deg(id_indi.worst.deviation)}}}};
  summary["tightening"] = {{"nmpc_6p67hz", tightening_table(id667.wbar, n100)},
                           {"nmpc_100hz", tightening_table(id100.wbar, n100)},
                           {"indi_robust_nmpc", tightening_table(id_indi.wbar, n100)},
                           {"residue_sup", tightening_table(residue_sup, n100)},
                           {"paper_3500", tightening_table(kPaperWbar667, n100)},
                           {"paper_1200", tightening_table(kPaperWbar100, n100)}};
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
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["wall_s"] = wall;

  // report.md
  std::ostringstream md;
  md << "# Paper study (Zhang & Wang, IFASD 2024), reproduced\n\n"
     << "`gustguard-sim --suite paper`" << (o.quick ? " (quick version)" : "") << ", G = " << G
     << " m/s, 1-cos at " << ol.gust.frequency_hz << " Hz, " << D << " s runs. Wall time "
     << fmt("%.1f", wall) << " s with " << o.workers << " worker processes.\n\n";
  md << "## Peak plunge and pitch at G = " << G << " m/s (paper 5.3, 5.4)\n\n"
     << "| scheme | peak plunge (mm) | plunge reduction | paper | peak pitch (deg) | pitch "
        "reduction | paper | share of prescient pitch reduction | LCO amplitude (deg) | time above "
        "20 deg (s) | max slack (deg) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, const std::string& shown) {
    const json& r = summary["schemes"][name];
    std::string pap_h = "-", pap_p = "-";
    for (const PaperRow& p : kPaper) {
      if (name == p.scheme) {
        pap_h = pct(p.plunge_pct);
        pap_p = pct(p.pitch_pct);
      }
    }
    if (name == "open_loop") pap_p = fmt("%.2f deg", kPaperOpenLoopPeakDeg);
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
  };
  row("open_loop", "open loop");
  row("nmpc", "nominal NMPC (100 Hz)");
  row("nmpc_6p67hz", "nominal NMPC (plan over 15 ticks)");
  row("robust_nmpc", fmt("robust NMPC (wbar = %.0f)", id100.wbar));
  row("indi_robust_nmpc", fmt("INDI-coupled robust NMPC (wbar = %.0f)", id100.wbar));
  row("indi_robust_nmpc_online", "INDI-coupled robust NMPC (online wbar)");
  row("indi_robust_nmpc_residue_bound",
      fmt("INDI-coupled robust NMPC (wbar = residue sup %.0f)", residue_sup));
  row("indi_robust_nmpc_identified_bound",
      fmt("INDI-coupled robust NMPC (wbar = INDI-identified %.0f)", id_indi.wbar));
  if (o.prescient) {
    const json& p = summary["prescient"];
    md << "| prescient bound (gust known, best of " << p["starts"] << " starts) | "
       << fmt("%.3f", 1e3 * p["peak_plunge_m"].get<double>()) << " | "
       << pct(p["plunge_reduction_pct"]) << " | - | "
       << fmt("%.3f", p["peak_pitch_deg"].get<double>()) << " | " << pct(p["pitch_reduction_pct"])
       << " | - | 100 % | - | - | - |\n";
  }
  md << "\nReductions are against this model's open loop (peak pitch "
     << fmt("%.2f", ols["peak_pitch_deg"].get<double>())
     << " deg; the paper's open loop: 24.43 deg). "
     << "The prescient bound is the lowest peak any flap history within +-10 deg reaches with the "
     << "gust known in advance (best local optimum found: an upper bound of the true limit).\n\n";

  md << "## Offline bounds wbar (paper 5.1, 5.2, 5.4)\n\n"
     << "| bound | ours (rad/s^2) | paper (rad/s^2) | deviations used | worst at (tick, step) "
        "|\n|---|---|---|---|---|\n"
     << "| nominal NMPC, plan over 15 ticks (6.67 Hz), G = 1..4 | " << fmt("%.0f", id667.wbar)
     << " | 3500 | " << id667.used << " | " << id667.worst.tick << ", " << id667.worst.step
     << " |\n"
     << "| nominal NMPC, 100 Hz, G = 1..4 | " << fmt("%.0f", id100.wbar)
     << " | 1200 (text also 1260) | " << id100.used << " | " << id100.worst.tick << ", "
     << id100.worst.step << " |\n"
     << "| INDI-coupled robust NMPC, G = 1..4 | " << fmt("%.0f", id_indi.wbar) << " | 220 | "
     << id_indi.used << " | " << id_indi.worst.tick << ", " << id_indi.worst.step << " |\n"
     << "| INDI residue supremum (eq. 15), G = 1..4 | " << fmt("%.0f", residue_sup)
     << " | - | - | - |\n"
     << "| online bound, mean / max over the G = 4 run | " << fmt("%.0f", online_mean) << " / "
     << fmt("%.0f", summary["wbar"]["online_max"].get<double>()) << " | - | - | - |\n\n"
     << "Reduction 100 Hz vs 6.67 Hz: " << pct(summary["wbar"]["reduction_100hz_vs_6p67hz_pct"])
     << " (paper 65.71 %); INDI-identified vs 100 Hz: "
     << pct(summary["wbar"]["reduction_indi_vs_100hz_pct"]) << " (paper 81.67 %).\n\n";

  md << "## Tightened pitch bounds (eq. 21 with the +-5 deg margin)\n\n"
     << "| wbar | B_a(1) (deg) | B_a(2) (deg) | bound at step 1 | bound at step 2 | steps with B_a "
        ">= 20 deg (infeasible without margin) | steps on the margin "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const char* k : {"paper_3500", "nmpc_6p67hz", "paper_1200", "nmpc_100hz", "indi_robust_nmpc",
                        "residue_sup"}) {
    const json& t = summary["tightening"][k];
    md << "| " << k << " = " << fmt("%.0f", t["wbar"].get<double>()) << " | "
       << fmt("%.2f", t["B_a1_deg"].get<double>()) << " | "
       << fmt("%.2f", t["B_a2_deg"].get<double>()) << " | +-"
       << fmt("%.2f", t["steps"][0]["bound_deg"].get<double>()) << " | +-"
       << fmt("%.2f", t["steps"][1]["bound_deg"].get<double>()) << " | " << t["infeasible_steps"]
       << " of 15 | " << t["margin_steps"] << " of 15 |\n";
  }
  md << "\nPaper: wbar = 3500 gives B_a(1) = 10.55 deg (+-9.45 deg) and infeasible sets from step "
        "2; "
     << "wbar = 1200 gives B_a(2) = 15.24 deg (+-4.76 deg, widened to +-5 by the margin) and "
     << "infeasible sets after step 2.\n\n";

  md << "## Solver\n\n| scheme | solves | failures | mean iterations | median (ms) | p99 (ms) | "
        "max (ms) |\n|---|---|---|---|---|---|---|\n";
  for (const char* k : {"nmpc", "robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online"}) {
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
  for (const char* k : {"indi_robust_nmpc", "indi_robust_nmpc_online"}) {
    const json& r = summary["schemes"][k];
    md << "| " << k << " | " << fmt("%.0f", r.value("residue_alpha_sup", 0.0)) << " | "
       << fmt("%.3f", r.value("command_saturation_share", 0.0)) << " | "
       << fmt("%.0f", r.value("wbar_online_mean", 0.0)) << " | "
       << fmt("%.0f", r.value("wbar_online_max", 0.0)) << " |\n";
  }
  md << "\nFigures: fig1_deviations_6p67hz.png, fig2_nmpc_100hz.png, fig3_phase_portraits.png, "
        "fig4_time_histories.png, fig5_tightened_tubes.png, fig6_online.png, "
        "fig7_bounds_online_offline.png, fig8_online_tube.png.\n";
  write_outputs(o, "paper", summary, variant(indi, "paper_suite", G, D), wall, start, md.str(),
                log);
  return summary;
}

// ---------------------------------------------------------------------------------------------
// Flap effectiveness: c_lb and c_mb scaled. At each scale the 100 Hz bound is identified again
// from that scale's nominal NMPC run at G (the paper's own procedure, reduced to the comparison
// gust), then the robust schemes use it.
nlohmann::json run_authority_suite(const SuiteOptions& o, const Log& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string start = sim::now_iso8601();
  const std::string runs = o.out_dir + "/runs";
  fs::create_directories(runs);
  const double D = o.duration_s, G = o.gust_mps;
  const Scenario ol = load_base(o, "openloop_g4"), n100 = load_base(o, "nmpc_100hz_g4"),
                 rob = load_base(o, "robust_nmpc_g4"), indi = load_base(o, "indi_robust_nmpc_g4"),
                 online = load_base(o, "indi_robust_nmpc_online_g4");
  auto scaled = [](Scenario s, double k) {
    s.params.c_lb *= k;
    s.params.c_mb *= k;
    s.parameter_overrides["c_lb"] = s.params.c_lb;
    s.parameter_overrides["c_mb"] = s.params.c_mb;
    return s;
  };
  std::vector<Case> a;
  std::vector<Job> extra;
  for (double k : o.authority_scales) {
    const std::string ks = fmt("x%g", k);
    a.push_back({"open_loop_" + ks, scaled(variant(ol, "open_loop_" + ks, G, D), k), false, false});
    a.push_back({"nmpc_" + ks, scaled(variant(n100, "nmpc_" + ks, G, D), k), true, false});
    a.push_back({"indi_robust_nmpc_online_" + ks,
                 scaled(variant(online, "indi_robust_nmpc_online_" + ks, G, D), k), false, false});
    if (o.prescient)
      extra.push_back(
          prescient_job(scaled(variant(ol, "prescient_" + ks, G, D), k), model::kAlpha));
  }
  log("authority suite: open loop, nominal NMPC, online INDI-coupled, prescient bound");
  const std::vector<json> ra = run_cases(a, o, runs, log, "authority", std::move(extra));
  std::vector<Case> b;
  std::vector<double> wbar;
  const double l = n100.controller.tightening.lipschitz;
  for (size_t i = 0; i < o.authority_scales.size(); ++i) {
    const double k = o.authority_scales[i];
    const std::string ks = fmt("x%g", k);
    wbar.push_back(bound::identify_wbar(deviations_of(ra[3 * i + 1]), l).wbar);
    Scenario r = scaled(variant(rob, "robust_nmpc_" + ks, G, D), k);
    r.controller.wbar = wbar.back();
    b.push_back({"robust_nmpc_" + ks, r, false, false});
    Scenario n = scaled(variant(indi, "indi_robust_nmpc_" + ks, G, D), k);
    n.controller.wbar = wbar.back();
    b.push_back({"indi_robust_nmpc_" + ks, n, false, false});
  }
  const std::vector<json> rb = run_cases(b, o, runs, log, "authority, robust");
  json rows = json::array();
  std::ostringstream md;
  md << "# Flap-effectiveness sweep\n\n`gustguard-sim --suite authority`: `c_lb` and `c_mb` "
        "scaled, G = "
     << G << " m/s. Peak-pitch reduction against the open loop of the same scale (the open loop "
     << "does not depend on the flap); wbar identified at 100 Hz from that scale's nominal NMPC "
        "run.\n\n"
     << "| scale | wbar (rad/s^2) | nominal NMPC | robust NMPC | INDI-coupled robust NMPC | "
        "INDI-coupled, online | prescient bound | INDI-coupled share of prescient "
        "|\n|---|---|---|---|---|---|---|---|\n";
  const size_t np = o.authority_scales.size();
  for (size_t i = 0; i < np; ++i) {
    const double k = o.authority_scales[i];
    const json ols = ra[3 * i]["summary"];
    const json rn = scheme_row(ra[3 * i + 1]["summary"], ols),
               ron = scheme_row(ra[3 * i + 2]["summary"], ols),
               rr = scheme_row(rb[2 * i]["summary"], ols),
               ri = scheme_row(rb[2 * i + 1]["summary"], ols);
    json row = {{"scale", k},
                {"wbar", wbar[i]},
                {"open_loop", scheme_row(ols, ols)},
                {"nmpc", rn},
                {"robust_nmpc", rr},
                {"indi_robust_nmpc", ri},
                {"indi_robust_nmpc_online", ron}};
    std::string pres = "-", share = "-";
    if (o.prescient) {
      const PrescientResult p = prescient_from(ra[3 * np + i]);
      row["prescient"] = prescient_json(p, ols["peak_pitch_deg"], true);
      const double pr = row["prescient"]["pitch_reduction_pct"];
      pres = pct(pr) + fmt(" (%.2f deg)", p.peak_deg_or_mm);
      share = fmt("%.0f %%", 100.0 * ri["pitch_reduction_pct"].get<double>() / pr);
    }
    rows.push_back(row);
    auto cell = [](const json& r) {
      return pct(r["pitch_reduction_pct"]) + fmt(" (%.2f deg)", r["peak_pitch_deg"].get<double>());
    };
    md << "| " << fmt("%g", k) << " | " << fmt("%.0f", wbar[i]) << " | " << cell(rn) << " | "
       << cell(rr) << " | " << cell(ri) << " | " << cell(ron) << " | " << pres << " | " << share
       << " |\n";
  }
  md << "\nPaper, at the published flap effectiveness: nominal 6.54 %, robust 19.72 %, "
        "INDI-coupled "
        "33.70 % peak-pitch reduction.\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json summary = {{"suite", "authority"}, {"gust_mps", G}, {"rows", rows}, {"wall_s", wall}};
  write_outputs(o, "authority", summary, variant(indi, "authority_suite", G, D), wall, start,
                md.str(), log);
  return summary;
}

// ---------------------------------------------------------------------------------------------
// The gust map: every scheme over amplitude x frequency, and per frequency the largest amplitude
// each keeps within the pitch limit, by bisection (assuming, as the map shows, that a scheme that
// holds an amplitude holds every smaller one).
nlohmann::json run_gustmap_suite(const SuiteOptions& o, const Log& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string start = sim::now_iso8601();
  fs::create_directories(o.out_dir);
  std::map<std::string, Scenario> base = {
      {"open_loop", load_base(o, "openloop_g4")},
      {"nmpc", load_base(o, "nmpc_100hz_g4")},
      {"robust_nmpc", load_base(o, "robust_nmpc_g4")},
      {"indi_robust_nmpc", load_base(o, "indi_robust_nmpc_g4")},
      {"indi_robust_nmpc_online", load_base(o, "indi_robust_nmpc_online_g4")}};
  const double limit = base["open_loop"].controller.tightening.limit_deg;
  // Long enough for the gust and the peak that follows it.
  auto make = [&](const std::string& scheme, double A, double f) {
    Scenario s = base.at(scheme);
    s.name = scheme + fmt("_A%g", A) + fmt("_f%g", f);
    s.gust.amplitude_mps = A;
    s.gust.frequency_hz = f;
    s.duration_s = o.quick ? s.gust.start_s + 1.0 / f + 0.5 : s.gust.start_s + 1.0 / f + 1.5;
    return s;
  };
  std::vector<Case> grid;
  for (const std::string& sc : o.map_schemes) {
    for (double f : o.map_frequencies) {
      for (double A : o.map_amplitudes)
        grid.push_back({sc + fmt("_A%g", A) + fmt("_f%g", f), make(sc, A, f), false, false});
    }
  }
  log("gust map: " + std::to_string(grid.size()) + " runs");
  const std::vector<json> rg = run_cases(grid, o, "", log, "gust map");
  json cells = json::array();
  for (size_t i = 0; i < grid.size(); ++i) {
    const json& s = rg[i]["summary"];
    cells.push_back(
        {{"scheme", o.map_schemes[i / (o.map_frequencies.size() * o.map_amplitudes.size())]},
         {"amplitude_mps", grid[i].s.gust.amplitude_mps},
         {"frequency_hz", grid[i].s.gust.frequency_hz},
         {"peak_pitch_deg", s["peak_pitch_deg"]},
         {"time_above_20deg_s", s["time_above_20deg_s"]},
         {"lco_pitch_amplitude_deg", s["lco_pitch_amplitude_deg"]}});
  }
  // Bisection, all (scheme, frequency) chains advanced together so that both cores are busy.
  struct Chain {
    std::string scheme;
    double f, lo, hi;
  };
  std::vector<Chain> chains;
  for (const std::string& sc : o.map_schemes) {
    for (double f : o.map_frequencies) chains.push_back({sc, f, 0.0, o.bisection_max_mps});
  }
  int round = 0;
  while (true) {
    std::vector<Case> cs;
    std::vector<size_t> which;
    for (size_t i = 0; i < chains.size(); ++i) {
      if (chains[i].hi - chains[i].lo <= o.bisection_tol_mps) continue;
      const double mid = 0.5 * (chains[i].lo + chains[i].hi);
      cs.push_back({"bisect", make(chains[i].scheme, mid, chains[i].f), false, false});
      which.push_back(i);
    }
    if (cs.empty()) break;
    ++round;
    const std::vector<json> rr = run_cases(cs, o, "", log, fmt("bisection round %.0f", round));
    for (size_t j = 0; j < cs.size(); ++j) {
      Chain& c = chains[which[j]];
      const bool holds = rr[j]["summary"]["peak_pitch_deg"].get<double>() <= limit;
      (holds ? c.lo : c.hi) = cs[j].s.gust.amplitude_mps;
    }
  }
  json largest = json::array();
  std::ostringstream md;
  md << "# Gust map\n\n`gustguard-sim --suite gustmap`: peak pitch over gust amplitude x frequency "
        "for every scheme (robust schemes with their scenario's wbar), and per frequency the "
        "largest "
        "1-cos amplitude each scheme keeps within +-"
     << limit << " deg (bisection to " << o.bisection_tol_mps << " m/s, up to "
     << o.bisection_max_mps << " m/s).\n\n"
     << "## Largest amplitude kept within +-" << limit << " deg (m/s)\n\n| frequency (Hz) |";
  for (const auto& sc : o.map_schemes) md << " " << sc << " |";
  md << " INDI-coupled margin over open loop |\n|---|";
  for (size_t i = 0; i <= o.map_schemes.size(); ++i) md << "---|";
  md << "\n";
  for (size_t fi = 0; fi < o.map_frequencies.size(); ++fi) {
    md << "| " << fmt("%g", o.map_frequencies[fi]) << " |";
    double ol_amp = 0, indi_amp = 0;
    for (size_t si = 0; si < o.map_schemes.size(); ++si) {
      const Chain& c = chains[si * o.map_frequencies.size() + fi];
      largest.push_back(
          {{"scheme", c.scheme}, {"frequency_hz", c.f}, {"largest_amplitude_mps", c.lo}});
      md << " " << fmt("%.2f", c.lo) << " |";
      if (c.scheme == "open_loop") ol_amp = c.lo;
      if (c.scheme == "indi_robust_nmpc") indi_amp = c.lo;
    }
    md << " " << fmt("%+.2f", indi_amp - ol_amp) << " |\n";
  }
  md << "\n## Peak pitch (deg) on the grid\n\n";
  size_t idx = 0;
  for (const std::string& sc : o.map_schemes) {
    md << "### " << sc << "\n\n| f (Hz) \\ A (m/s) |";
    for (double A : o.map_amplitudes) md << " " << fmt("%g", A) << " |";
    md << "\n|---|";
    for (size_t i = 0; i < o.map_amplitudes.size(); ++i) md << "---|";
    md << "\n";
    for (double f : o.map_frequencies) {
      md << "| " << fmt("%g", f) << " |";
      for (size_t i = 0; i < o.map_amplitudes.size(); ++i) {
        const double pk = cells[idx++]["peak_pitch_deg"];
        md << " " << fmt("%.1f", pk) << (pk > limit ? "*" : "") << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
  md << "`*`: beyond +-" << limit
     << " deg. Heat maps: gustmap_peak_pitch.png, gustmap_violation.png.\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json summary = {{"suite", "gustmap"},
                  {"limit_deg", limit},
                  {"amplitudes_mps", o.map_amplitudes},
                  {"frequencies_hz", o.map_frequencies},
                  {"schemes", o.map_schemes},
                  {"cells", cells},
                  {"largest_amplitude", largest},
                  {"bisection_rounds", round},
                  {"wall_s", wall}};
  write_outputs(o, "gustmap", summary, base["indi_robust_nmpc"], wall, start, md.str(), log);
  return summary;
}

}  // namespace gustguard::study
