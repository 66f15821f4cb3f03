// `--suite preview`: preview_nmpc (deploy/scenarios/preview_nmpc_g4.yaml) against its gust
// sensor's lead and noise, against the sensor's bandwidth, and at 3x flap authority: the share
// of the prescient pitch reduction of each, beside the disturbance-aware scheme (decay, no
// preview) of the same scale, and the in-process solve times with and without the preview.
#include <cmath>

#include "gustguard/study/suite.hpp"
#include "report.hpp"
#include "rows.hpp"
#include "runner.hpp"

namespace gustguard::study {

using nlohmann::json;
using scenario::Scenario;
using namespace detail;

namespace {

// The base scenario's sensor with lead [ms], noise [share of G] and bandwidth [Hz]; the worker's
// still-air band scales with the noise (0.75 of its standard deviation: the base scenario's
// 0.15 m/s at 5 %).
Scenario with_sensor(Scenario s, double lead_ms, double noise, double bandwidth_hz) {
  s.sensors.gust_preview.lead_ms = lead_ms;
  s.sensors.gust_preview.distance_m = 0.0;
  s.sensors.gust_preview.noise_fraction = noise;
  s.sensors.gust_preview.bandwidth_hz = bandwidth_hz;
  s.scheme_params["deadband_mps"] = 0.75 * noise * s.gust.amplitude_mps;
  return s;
}

Scenario scaled(Scenario s, double k) {
  s.parameter_overrides["c_lb"] = s.params.c_lb * k;
  s.parameter_overrides["c_mb"] = s.params.c_mb * k;
  scenario::resolve_parameters(s);
  return s;
}

// [%] share of the prescient reduction of a run against its scale's open loop and bound [deg].
double share(const json& summary, double ol_deg, double prescient_deg) {
  return 100.0 * (ol_deg - summary["peak_pitch_deg"].get<double>()) / (ol_deg - prescient_deg);
}

std::string cell(const json& c) {
  return fmt("%.1f %%", c["share_pct"].get<double>()) +
         fmt(" (%.3f deg", c["peak_pitch_deg"].get<double>()) +
         fmt(", LCO %.4f)", c["lco_pitch_amplitude_deg"].get<double>());
}

std::string report(const json& sm) {
  std::string r = "# Preview suite\n\n";
  r += "`gustguard-sim --suite preview`: `preview_nmpc` at G = " + fmt("%g", sm["gust_mps"]) +
       " m/s, 2 Hz; the sensor of `preview_nmpc_g4.yaml` (50 Hz, 1 kHz, seed 1; 20 ms averaging) "
       "with its lead, noise (share of G) and bandwidth varied, the still-air band 0.75 of the "
       "noise's standard deviation; offline wbar 1200. Share of the prescient pitch reduction "
       "against the open loop of the same scale (peak pitch, LCO amplitude over the last "
       "second).\n";
  for (const json& sc : sm["scales"]) {
    r += "\n## Lead and noise at " + fmt("%gx", sc["scale"]) + " flap authority\n\n";
    r += "Open loop " + fmt("%.3f deg", sc["open_loop_deg"]) + ", prescient bound " +
         fmt("%.3f deg", sc["prescient_deg"]) + ", disturbance-aware NMPC (decay, no preview) " +
         cell(sc["decay"]) + ".\n\n| lead (ms) |";
    for (double n : sm["noises"]) r += fmt(" noise %g %% |", 100.0 * n);
    r += "\n|---|";
    for (size_t i = 0; i < sm["noises"].size(); ++i) r += "---|";
    r += "\n";
    for (const json& row : sc["leads"]) {
      r += fmt("| %g |", row["lead_ms"]);
      for (const json& c : row["cells"]) {
        r += ' ';
        r += cell(c);
        r += " |";
      }
      r += "\n";
    }
  }
  r += "\n## Sensor bandwidth\n\nAt 1x, the base scenario's lead and noise.\n\n"
       "| bandwidth (Hz) | share of prescient | peak pitch (deg) | LCO (deg) | residue sup "
       "(rad/s^2) |\n|---|---|---|---|---|\n";
  for (const json& b : sm["bandwidths"]) {
    const double bw = b["bandwidth_hz"];
    r += (bw > 0.0 ? fmt("| %g", bw) : std::string("| none (no lag)")) +
         fmt(" | %.1f %%", b["share_pct"]) + fmt(" | %.3f", b["peak_pitch_deg"]) +
         fmt(" | %.4f", b["lco_pitch_amplitude_deg"]) + fmt(" | %.0f |\n", b["residue_alpha_sup"]);
  }
  const json& st = sm["solve_ms"];
  r += "\n## Solve times in these runs\n\nIn-process, the base scenario against the "
       "disturbance-aware one, same suite (wall clock of the workers' runs; the benchmark is "
       "`gustguard-bench-nmpc --disturbance preview`): median " +
       fmt("%.2f", st["preview"]["median"]) + fmt(" / p99 %.2f ms", st["preview"]["p99"]) +
       " with the preview, " + fmt("%.2f", st["decay"]["median"]) +
       fmt(" / p99 %.2f ms", st["decay"]["p99"]) + " without.\n";
  return r;
}

}  // namespace

nlohmann::json run_preview_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, true);
  const BaseScenarios& base = ctx.base;
  const double D = o.duration_s, G = o.gust_mps;
  const Scenario pbase = scenario::load_scenario(o.scenarios_dir + "/preview_nmpc_g4.yaml");
  const std::vector<double> leads =
      o.quick ? std::vector<double>{0, 40, 100} : std::vector<double>{0, 10, 20, 40, 60, 100, 150};
  const std::vector<double> noises =
      o.quick ? std::vector<double>{0.0, 0.05} : std::vector<double>{0.0, 0.02, 0.05, 0.1};
  const std::vector<double> bandwidths = {0.0, 100.0, 50.0, 20.0, 10.0};
  const std::vector<double> scales = {1.0, 3.0};
  std::vector<Case> c;
  std::vector<Job> extra;
  for (double k : scales) {
    const std::string ks = fmt("x%g", k);
    c.push_back({"open_loop_" + ks, scaled(variant(base.open_loop, "open_loop_" + ks, G, D), k),
                 false, false});
    c.push_back({"decay_" + ks,
                 scaled(variant(base.disturbance_aware_nmpc, "decay_" + ks, G, D), k), false,
                 false});
    for (double lead : leads) {
      for (double n : noises) {
        const std::string name = "preview_" + ks + fmt("_lead%g", lead) + fmt("_noise%g", n);
        c.push_back({name, scaled(with_sensor(variant(pbase, name, G, D), lead, n, 50.0), k), false,
                     false});
      }
    }
    if (o.prescient)
      extra.push_back(prescient_job(scaled(variant(base.open_loop, "prescient_" + ks, G, D), k),
                                    model::kAlpha));
  }
  for (double bw : bandwidths) {
    const std::string name = fmt("bandwidth_%g", bw);
    c.push_back({name, with_sensor(variant(pbase, name, G, D), 100.0, 0.05, bw), false, false});
  }
  log("preview suite: lead x noise at 1x and 3x, bandwidth, prescient bounds");
  const std::vector<json> r = run_cases(c, o, ctx.run.runs, log, "preview", std::move(extra));
  const size_t per_scale = 2 + leads.size() * noises.size();
  json scales_j = json::array();
  for (size_t si = 0; si < scales.size(); ++si) {
    const json& ol = r[si * per_scale]["summary"];
    const double ol_deg = ol["peak_pitch_deg"];
    const double pr_deg = o.prescient ? prescient_json(prescient_from(r[c.size() + si]), ol_deg,
                                                       true)["peak_pitch_deg"]
                                            .get<double>()
                                      : NAN;
    auto cell_of = [&](const json& s) {
      return json{{"share_pct", share(s, ol_deg, pr_deg)},
                  {"peak_pitch_deg", s["peak_pitch_deg"]},
                  {"lco_pitch_amplitude_deg", s["lco_pitch_amplitude_deg"]},
                  {"fallback_solves",
                   s.contains("preview") ? s["preview"]["fallback_solves"] : json(nullptr)}};
    };
    json rows = json::array();
    for (size_t li = 0; li < leads.size(); ++li) {
      json cells = json::array();
      for (size_t ni = 0; ni < noises.size(); ++ni) {
        cells.push_back(cell_of(r[si * per_scale + 2 + li * noises.size() + ni]["summary"]));
      }
      rows.push_back({{"lead_ms", leads[li]}, {"cells", cells}});
    }
    scales_j.push_back({{"scale", scales[si]},
                        {"open_loop_deg", ol_deg},
                        {"prescient_deg", pr_deg},
                        {"decay", cell_of(r[si * per_scale + 1]["summary"])},
                        {"leads", rows}});
  }
  const double ol1 = scales_j[0]["open_loop_deg"], pr1 = scales_j[0]["prescient_deg"];
  json bws = json::array();
  for (size_t bi = 0; bi < bandwidths.size(); ++bi) {
    const json& s = r[scales.size() * per_scale + bi]["summary"];
    bws.push_back({{"bandwidth_hz", bandwidths[bi]},
                   {"share_pct", share(s, ol1, pr1)},
                   {"peak_pitch_deg", s["peak_pitch_deg"]},
                   {"lco_pitch_amplitude_deg", s["lco_pitch_amplitude_deg"]},
                   {"residue_alpha_sup", s["residue_alpha_sup"]}});
  }
  // The base scenario's case at 1x (lead 100 ms, 5 %: the bandwidth row at 50 Hz) and the
  // disturbance-aware run of the same scale.
  const json& pb = r[scales.size() * per_scale + 2]["summary"]["nmpc"];
  const json& db = r[1]["summary"]["nmpc"];
  const json solve = {{"preview", {{"median", pb["solve_ms_median"]}, {"p99", pb["solve_ms_p99"]}}},
                      {"decay", {{"median", db["solve_ms_median"]}, {"p99", db["solve_ms_p99"]}}}};
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "preview"}, {"gust_mps", G},     {"noises", noises},
                  {"scales", scales_j}, {"bandwidths", bws}, {"solve_ms", solve},
                  {"wall_s", wall}};
  write_outputs(o, "preview", summary, variant(pbase, "preview_suite", G, D), wall, ctx.run.start,
                report(summary), log);
  return summary;
}

}  // namespace gustguard::study
