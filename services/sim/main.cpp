// gustguard-sim: runs a scenario in one process (plant and controller in lockstep, no DDS) and
// writes its run directory.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/sim/run.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-sim: the in-process runner"};
  std::string scenario_path, out_dir, log_level = "info";
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--out", out_dir, "run directory to write")->required();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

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
    spdlog::info("max pitch {:.3f} deg, min pitch {:.3f} deg, peak plunge {:.3f} mm, LCO amplitude {:.3f} deg",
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
