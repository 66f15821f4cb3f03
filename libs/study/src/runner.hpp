#pragma once
// What every suite does with its runs: build them from the base scenarios, run them in worker
// processes (pool.hpp), collect their summaries and the plans' pitch deviations, and write the
// suite's outputs. Internal to libs/study.
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/bound/identification.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/study/pool.hpp"
#include "gustguard/study/prescient.hpp"
#include "gustguard/study/suite.hpp"
#include "published.hpp"

namespace gustguard::study::detail {

// One closed-loop (or open-loop) run made by a suite.
struct Case {
  std::string label;
  scenario::Scenario s;
  bool deviations = false;  // collect predicted-vs-real pitch deviations
  bool keep_trajectory = true;
};

// printf-style formatting of one number.
std::string fmt(const char* f, double v);
// "12.34 %"
std::string pct(double v);

// The base scenarios of o.scenarios_dir that the suites vary.
struct BaseScenarios {
  scenario::Scenario open_loop, nmpc_100hz, nmpc_6p67hz, robust_nmpc, indi_robust_nmpc,
      indi_robust_nmpc_online, disturbance_aware_nmpc;
};
BaseScenarios load_bases(const SuiteOptions& o);

// A suite's clock, its start time and its runs/ directory ("" for a suite that keeps no runs).
struct SuiteStart {
  std::chrono::steady_clock::time_point t0;
  std::string start;  // ISO 8601
  std::string runs;
  double elapsed_s() const;
};
// What every suite starts from: its clock and directories, the base scenarios, the paper's
// figures (SuiteOptions::published_figures).
struct SuiteContext {
  SuiteStart run;
  BaseScenarios base;
  PublishedFigures published;
};
// Creates o.out_dir (and o.out_dir/runs with keep_runs) and loads what the suite starts from.
SuiteContext begin_suite(const SuiteOptions& o, bool keep_runs);
// `s` renamed, with gust amplitude G [m/s] and length duration_s [s].
scenario::Scenario variant(scenario::Scenario s, const std::string& name, double G,
                           double duration_s);

// Runs the cases (and the extra jobs after them) in o.workers processes; the results come back
// in order, {"label", "summary"[, "deviations"]} per case. Throws on a failed job. With a
// non-empty runs_dir, the cases that keep their trajectory write runs_dir/<label>/.
std::vector<nlohmann::json> run_cases(const std::vector<Case>& cases, const SuiteOptions& o,
                                      const std::string& runs_dir, const Log& log,
                                      const std::string& phase, std::vector<Job> extra = {});

// The pitch deviations a case's result carries.
std::vector<bound::PitchDeviation> deviations_of(const nlohmann::json& r);

// A job computing the prescient bound of x[state] for s's gust and initial state, and its
// result read back.
Job prescient_job(const scenario::Scenario& s, int state);
PrescientResult prescient_from(const nlohmann::json& j);
// How a prescient bound was found and its flap history: the fields its job result and its
// summary row share.
nlohmann::json prescient_fields(const PrescientResult& r);

// summary.json, manifest.json (from `base`, with the suite's options), report.md and the figures
// (deploy/tools/plot_suite.py) of a suite in o.out_dir.
void write_outputs(const SuiteOptions& o, const std::string& suite, const nlohmann::json& summary,
                   const scenario::Scenario& base, double wall_s, const std::string& start,
                   const std::string& report, const Log& log);

}  // namespace gustguard::study::detail
