#pragma once
// The study suites of gustguard-sim: `--suite paper` (Zhang & Wang's sections 5.1-5.4 end to
// end, with the prescient bound beside them), `--suite authority` (flap-effectiveness sweep) and
// `--suite gustmap` (amplitude x frequency map, beyond the paper). Each writes a directory with
// report.md, summary.json, manifest.json, the runs it made and PNG figures.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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
};

using Log = std::function<void(const std::string&)>;

nlohmann::json run_paper_suite(const SuiteOptions& o, const Log& log);
nlohmann::json run_authority_suite(const SuiteOptions& o, const Log& log);
nlohmann::json run_gustmap_suite(const SuiteOptions& o, const Log& log);
// `--suite bounds`: online against offline bound where the tightening could bind.
nlohmann::json run_bounds_suite(const SuiteOptions& o, const Log& log);

}  // namespace gustguard::study
