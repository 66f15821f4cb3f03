#include "runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"

namespace gustguard::study::detail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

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

void check(const json& r) {
  if (r.contains("error")) throw std::runtime_error(r["error"].get<std::string>());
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
  std::string tools;
  try {
    tools = config::data_dir("tools", "GUSTGUARD_TOOLS_DIR");
  } catch (const config::ConfigError& e) {
    log(std::string("figures: no plot_suite.py: ") + e.what());
    return;
  }
  const std::string cmd =
      "/usr/bin/python3 '" + tools + "/plot_suite.py' --suite " + suite + " '" + o.out_dir + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) log("figures: " + tools + "/plot_suite.py failed (exit " + std::to_string(rc) + ")");
}

}  // namespace

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pct(double v) { return fmt("%.2f %%", v); }

BaseScenarios load_bases(const SuiteOptions& o) {
  const auto load = [&](const char* name) {
    return scenario::load_scenario(o.scenarios_dir + "/" + name + ".yaml");
  };
  return {load("openloop_g4"),
          load("nmpc_100hz_g4"),
          load("nmpc_6p67hz_g4"),
          load("robust_nmpc_g4"),
          load("indi_robust_nmpc_g4"),
          load("indi_robust_nmpc_online_g4"),
          load("disturbance_aware_nmpc_g4")};
}

double SuiteStart::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SuiteContext begin_suite(const SuiteOptions& o, bool keep_runs) {
  SuiteStart s{std::chrono::steady_clock::now(), sim::now_iso8601(),
               keep_runs ? o.out_dir + "/runs" : ""};
  fs::create_directories(keep_runs ? s.runs : o.out_dir);
  return {s, load_bases(o), published_figures(o)};
}

Scenario variant(Scenario s, const std::string& name, double G, double duration_s) {
  s.name = name;
  s.gust.amplitude_mps = G;
  s.duration_s = duration_s;
  return s;
}

std::vector<json> run_cases(const std::vector<Case>& cases, const SuiteOptions& o,
                            const std::string& runs_dir, const Log& log, const std::string& phase,
                            std::vector<Job> extra) {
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

std::vector<bound::PitchDeviation> deviations_of(const json& r) {
  std::vector<bound::PitchDeviation> v;
  if (!r.contains("deviations")) return v;
  for (const auto& d : r["deviations"]) {
    v.push_back({d[0].get<long>(), d[1].get<int>(), d[2].get<double>(), d[3].get<double>()});
  }
  return v;
}

json prescient_fields(const PrescientResult& r) {
  return {
      {"best_start", r.best_start}, {"starts", r.starts}, {"converged_starts", r.converged_starts},
      {"wall_s", r.wall_s},         {"beta_c", r.beta_c}, {"control_step_s", r.control_step_s}};
}

Job prescient_job(const Scenario& s, int state) {
  return {std::string("prescient bound, ") + (state == model::kAlpha ? "pitch" : "plunge") +
              ", G = " + fmt("%.2g", s.gust.amplitude_mps) + " m/s",
          [s, state] {
            PrescientOptions po;
            po.state_index = state;
            const PrescientResult r =
                prescient_bound(s.plant_params(), s.gust, s.initial_state, po);
            json j = prescient_fields(r);
            j["peak"] = r.peak;
            j["peak_deg_or_mm"] = r.peak_deg_or_mm;
            j["start_peaks"] = r.start_peaks;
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

void write_outputs(const SuiteOptions& o, const std::string& suite, const json& summary,
                   const Scenario& base, double wall_s, const std::string& start,
                   const std::string& report, const Log& log) {
  sim::write_json(summary, o.out_dir + "/summary.json");
  sim::write_json(manifest(o, suite, base, wall_s, start), o.out_dir + "/manifest.json");
  write_text(o.out_dir + "/report.md", report);
  make_figures(o, suite, log);
}

}  // namespace gustguard::study::detail
