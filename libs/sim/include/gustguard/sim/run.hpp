#pragma once
// The in-process runner: plant and control scheme in one loop, in the lockstep order of
// architecture.md, and the run directory it writes (trajectory.csv, summary.json, manifest.json).
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/control_scheme.hpp"

namespace gustguard::sim {

// A run held in memory: one row per 1 kHz sample.
struct Trajectory {
  std::vector<std::string> columns;  // t,h,alpha,hdot,alphadot,beta,beta_c,gust, extras...
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const;  // -1 if absent
  std::vector<double> series(const std::string& name) const;
};

// Figures every run reports (summary.json).
struct Metrics {
  double max_pitch_deg = 0, min_pitch_deg = 0, peak_pitch_deg = 0;
  double peak_plunge_m = 0;
  double lco_pitch_amplitude_deg = 0;  // half the peak-to-peak pitch over the last second
  // sqrt(2) x the pitch's RMS about its mean over the last second: the amplitude of a sustained
  // sine, and well below the half peak-to-peak of motion driven by sensor noise (whose peaks
  // stand about 3 standard deviations out), so the two together tell an LCO from noise.
  double lco_rms_amplitude_deg = 0;
  double time_above_limit_s = 0;  // time with |alpha| > 20 deg
};
Metrics compute_metrics(const Trajectory& tr, double limit_deg = 20.0);

using Progress = std::function<void(double fraction)>;

// Runs the scenario with the scheme it names; `scheme` overrides it when given.
Trajectory run(const scenario::Scenario& s, scheme::ControlScheme* scheme = nullptr,
               const Progress& progress = {});

nlohmann::json summary_json(const scenario::Scenario& s, const Trajectory& tr);
nlohmann::json manifest_json(const scenario::Scenario& s, double wall_time_s,
                             const std::string& start_time_iso);

void write_trajectory_csv(const Trajectory& tr, const std::string& path);
void write_json(const nlohmann::json& j, const std::string& path);

// Runs and writes DIR/trajectory.csv, DIR/summary.json, DIR/manifest.json. Returns the summary.
nlohmann::json run_to_directory(const scenario::Scenario& s, const std::string& dir,
                                const Progress& progress = {});

std::string now_iso8601();
std::string host_name();

}  // namespace gustguard::sim
