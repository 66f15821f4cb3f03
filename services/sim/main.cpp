// gustguard-sim: runs a scenario in one process (plant and controller in lockstep, no DDS) and
// writes its run directory.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/keys.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/study/pool.hpp"
#include "gustguard/study/suite.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-sim: the in-process runner"};
  std::string scenario_path, out_dir, log_level = "info", suite;
  int workers = gustguard::study::default_workers();
  bool quick = false, no_figures = false;
  auto* scen = app.add_option("--scenario", scenario_path, "scenario YAML file");
  auto* su = app.add_option("--suite", suite,
                            "run a study instead: paper, authority, gustmap, bounds, robustness, "
                            "flowspeed, recovery, preview")
                 ->check(CLI::IsMember({"paper", "authority", "gustmap", "bounds", "robustness",
                                        "flowspeed", "recovery", "preview"}));
  scen->excludes(su);
  std::string study_file, shard;
  std::vector<std::string> merge_dirs;
  app.add_option("--study", study_file,
                 "the robustness study file (default: the project's studies/robustness.yaml)");
  app.add_option("--shard", shard,
                 "I/N: run the I-th of N shares of the suite's runs (1-based) and write "
                 "partial.json, for --merge");
  auto* mg = app.add_option("--merge", merge_dirs,
                            "DIR...: combine the partial.json of every shard into the suite's "
                            "summary, report and figures in --out");
  mg->excludes(scen);
  mg->excludes(su);
  app.add_option("--out", out_dir, "run directory to write")->required();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  app.add_option("--workers", workers, "worker processes for a suite (default: cores)")
      ->check(CLI::Range(1, 64));
  app.add_flag("--quick", quick, "a suite's short version (fewer gusts, shorter runs), as in CI");
  app.add_flag("--no-figures", no_figures, "a suite without its PNG figures");
  // Before --out is required: the page is printed during the parse, and the run ends there.
  app.add_flag_callback(
      "--scenario-keys-md",
      [] {
        std::fputs(gustguard::scenario::scenario_keys_markdown().c_str(), stdout);
        throw CLI::Success();
      },
      "print docs/scenario.md (every scenario key, its rules and the schemes) and exit");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  if (scenario_path.empty() && suite.empty() && merge_dirs.empty()) {
    std::fprintf(stderr, "gustguard-sim: give --scenario FILE, --suite NAME or --merge DIR...\n");
    return 2;
  }
  if (!suite.empty() || !merge_dirs.empty()) {
    gustguard::study::SuiteOptions o;
    o.out_dir = std::filesystem::absolute(out_dir).string();
    o.scenarios_dir = gustguard::scenario::scenarios_dir();
    o.study_file = study_file;
    o.workers = workers;
    o.quick = quick;
    o.figures = !no_figures;
    if (!shard.empty()) {
      long i = 0, n = 0;
      char tail = 0;
      if (std::sscanf(shard.c_str(), "%ld/%ld%c", &i, &n, &tail) != 2 || n < 1 || i < 1 || i > n) {
        std::fprintf(stderr, "gustguard-sim: --shard '%s': expected I/N with 1 <= I <= N\n",
                     shard.c_str());
        return 2;
      }
      if (suite != "robustness") {
        std::fprintf(stderr,
                     "gustguard-sim: --shard: only --suite robustness splits into shards\n");
        return 2;
      }
      o.shard_index = i - 1;
      o.shard_count = n;
    }
    if (quick) {
      o.duration_s = 3.0;
      o.identification_gusts = {2.0, 4.0};
      o.map_amplitudes = {1.0, 4.0};
      o.map_frequencies = {1.0, 3.0};
      o.map_schemes = {"open_loop", "indi_robust_nmpc"};
      o.bisection_tol_mps = 0.5;
      o.authority_scales = {1.0, 3.0};
    }
    const auto log = [](const std::string& m) { spdlog::info("{}", m); };
    try {
      if (o.study_file.empty() && suite == "robustness") {
        o.study_file =
            gustguard::config::data_dir("studies", "GUSTGUARD_STUDIES_DIR") + "/robustness.yaml";
      }
      std::filesystem::create_directories(o.out_dir);
      if (suite == "paper") gustguard::study::run_paper_suite(o, log);
      if (suite == "authority") gustguard::study::run_authority_suite(o, log);
      if (suite == "gustmap") gustguard::study::run_gustmap_suite(o, log);
      if (suite == "bounds") gustguard::study::run_bounds_suite(o, log);
      if (suite == "robustness") gustguard::study::run_robustness_suite(o, log);
      if (suite == "flowspeed") gustguard::study::run_flowspeed_suite(o, log);
      if (suite == "recovery") gustguard::study::run_recovery_suite(o, log);
      if (suite == "preview") gustguard::study::run_preview_suite(o, log);
      if (!merge_dirs.empty()) gustguard::study::merge_suite(merge_dirs, o, log);
      spdlog::info("wrote {}/report.md, summary.json, manifest.json", o.out_dir);
    } catch (const gustguard::config::ConfigError& e) {
      std::fprintf(stderr, "gustguard-sim: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gustguard-sim: suite %s: %s\n", suite.empty() ? "merge" : suite.c_str(),
                   e.what());
      return 1;
    }
    return 0;
  }

  gustguard::scenario::Scenario s;
  try {
    s = gustguard::scenario::load_scenario(scenario_path);
  } catch (const gustguard::config::ConfigError& e) {
    std::fprintf(stderr, "gustguard-sim: %s\n", e.what());
    return 2;
  }
  try {
    spdlog::info("scenario {} ({}), scheme {}, G = {} m/s at {} Hz, {} s", s.name, s.file,
                 s.controller.scheme, s.gust.amplitude_mps, s.gust.frequency_hz, s.duration_s);
    int last = -1;
    const auto summary = gustguard::sim::run_to_directory(s, out_dir, [&](double f) {
      const int pct = static_cast<int>(f * 100.0 + 0.5);
      if (pct / 10 != last / 10) {
        spdlog::info("{} {}: {:3d} %", s.controller.scheme, s.name, pct);
        last = pct;
      }
    });
    spdlog::info(
        "max pitch {:.3f} deg, min pitch {:.3f} deg, peak plunge {:.3f} mm, LCO amplitude {:.3f} "
        "deg",
        summary["max_pitch_deg"].get<double>(), summary["min_pitch_deg"].get<double>(),
        1e3 * summary["peak_plunge_m"].get<double>(),
        summary["lco_pitch_amplitude_deg"].get<double>());
    spdlog::info("wrote {}/trajectory.csv, summary.json, manifest.json",
                 std::filesystem::absolute(out_dir).string());
  } catch (const gustguard::config::ConfigError& e) {
    std::fprintf(stderr, "gustguard-sim: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gustguard-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
