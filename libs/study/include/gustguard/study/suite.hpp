#pragma once
// The study suites of gustguard-sim: `--suite paper` (Zhang & Wang's sections 5.1-5.4 end to
// end, with the prescient bound beside them), `--suite authority` (flap-effectiveness sweep) and
// `--suite gustmap` (amplitude x frequency map, beyond the paper). Each writes a directory with
// report.md, summary.json, manifest.json, the runs it made and PNG figures.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::study {

struct SuiteOptions {
  std::string out_dir;
  std::string scenarios_dir;  // where the base scenarios are (deploy/scenarios)
  int workers = 2;            // processes
  bool quick = false;         // the CI version: fewer gusts, shorter runs
  bool figures = true;        // call deploy/tools/plot_suite.py
  double duration_s = 5.0;    // every run's length
  std::vector<double> identification_gusts = {1.0, 2.0, 3.0, 4.0};  // [m/s]
  double gust_mps = 4.0;                                            // the comparison gust
  bool prescient = true;
  // The paper's published figures the reports set beside ours ("": the project's
  // deploy/reference/zhang_wang_2024.yaml).
  std::string published_figures;
  // gustmap
  std::vector<double> map_amplitudes = {0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0};  // [m/s]
  std::vector<double> map_frequencies = {0.5, 1.0, 2.0, 3.0, 4.0, 5.0};           // [Hz]
  double bisection_max_mps = 8.0;
  double bisection_tol_mps = 0.05;
  std::vector<std::string> map_schemes = {"open_loop",
                                          "nmpc",
                                          "robust_nmpc",
                                          "indi_robust_nmpc",
                                          "indi_robust_nmpc_online",
                                          "disturbance_aware_nmpc"};
  // authority
  std::vector<double> authority_scales = {1.0, 2.0, 3.0, 5.0, 10.0};
  // robustness: the study file (deploy/studies/robustness.yaml)
  std::string study_file;
  // --shard I/N: this run makes the draws i with i % N == I (0-based) and writes partial.json.
  long shard_index = 0;
  long shard_count = 1;
};

using Log = std::function<void(const std::string&)>;

nlohmann::json run_paper_suite(const SuiteOptions& o, const Log& log);
nlohmann::json run_authority_suite(const SuiteOptions& o, const Log& log);
nlohmann::json run_gustmap_suite(const SuiteOptions& o, const Log& log);
// `--suite bounds`: online against offline bound where the tightening could bind.
nlohmann::json run_bounds_suite(const SuiteOptions& o, const Log& log);

// `--suite robustness`: a seeded Monte Carlo over plant errors declared in a study file.
struct RobustnessFactor {
  std::string name;   // a scalar parameter, k_a0, flap (c_mb and c_lb) or sensor_delay_ms
  bool scale = true;  // scale: the model's value times the draw; else the draw itself
  double lo = 1.0, hi = 1.0;
  bool log = false;  // uniform in the logarithm
};
struct RobustnessStudy {
  std::string name, file;
  long draws = 0, quick_draws = 8;
  std::uint64_t seed = 1;
  double duration_s = 5.0, gust_mps = 4.0, lco_removed_deg = 0.05;
  std::vector<std::pair<std::string, std::string>> schemes;  // label, base scenario name
  std::vector<RobustnessFactor> factors;
  std::array<double, 5> noise_std{};  // reference noise, per state
  double noise_lo = 0.0, noise_hi = 0.0;
};
// Throws config::ConfigError naming the file and key.
RobustnessStudy load_robustness_study(const std::string& path);
// Draw `draw`'s factor values (and noise_scale): a function of (seed, draw) alone.
std::map<std::string, double> robustness_draw(const RobustnessStudy& st, long draw);
// The draw applied to the plant of `s` (plant.parameter_overrides, sensors).
void apply_robustness_draw(const RobustnessStudy& st, long draw,
                           const std::map<std::string, double>& d, scenario::Scenario* s);
// The runs of this shard's draws, every scheme each ({"draw", "scheme", "factors", figures}).
nlohmann::json run_robustness_draws(const SuiteOptions& o, const RobustnessStudy& st,
                                    const Log& log);
// The summary of a set of runs (any order): per scheme the share with the LCO removed, peak
// quantiles, time above 20 deg, solver failures, saturation, and the sensitivity table.
nlohmann::json summarize_robustness(const RobustnessStudy& st, const SuiteOptions& o,
                                    nlohmann::json runs);
nlohmann::json run_robustness_suite(const SuiteOptions& o, const Log& log);
// `--suite flowspeed`: open-loop LCO amplitude against airspeed (up and down), the linear flutter
// speed, and each scheme flying plants at other airspeeds.
nlohmann::json run_flowspeed_suite(const SuiteOptions& o, const Log& log);
// `--suite recovery`: starts outside the tightened constraints, no gust; where each scheme
// brings the wing back and removes the LCO.
nlohmann::json run_recovery_suite(const SuiteOptions& o, const Log& log);
// `--suite preview`: preview_nmpc against its gust sensor's lead, noise and bandwidth, at 1x and
// 3x flap authority (libs/study/src/preview_suite.cpp).
nlohmann::json run_preview_suite(const SuiteOptions& o, const Log& log);
// `gustguard-sim --merge DIR... --out DIR`: partial results of every shard into the summary,
// report and figures a single run writes.
nlohmann::json merge_suite(const std::vector<std::string>& dirs, const SuiteOptions& o,
                           const Log& log);

}  // namespace gustguard::study
