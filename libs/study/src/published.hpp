#pragma once
// The paper's published figures as data (deploy/reference/zhang_wang_2024.yaml), read through
// the validated config reader: the suites' reports set them beside their own. Internal to
// libs/study.
#include <map>
#include <string>

#include "gustguard/study/suite.hpp"

namespace gustguard::study::detail {

struct PublishedFigures {
  std::string file;                     // where they were read from
  double open_loop_peak_pitch_deg = 0;  // [deg]
  struct Reduction {
    double plunge_pct = 0, pitch_pct = 0;  // [%] against the open loop
  };
  std::map<std::string, Reduction> reductions;  // by scheme name
  // [rad/s^2] offline bounds
  double wbar_6p67hz = 0, wbar_100hz = 0, wbar_100hz_in_text = 0, wbar_indi = 0;
  double reduction_100hz_vs_6p67hz_pct = 0, reduction_indi_vs_100hz_pct = 0;  // [%]
  // [deg] B_a(1) and the step-1 bound at the 6.67 Hz wbar, B_a(2) and the step-2 bound at 100 Hz
  double B_a1_6p67hz_deg = 0, bound1_6p67hz_deg = 0, B_a2_100hz_deg = 0, bound2_100hz_deg = 0;
};

// Throws config::ConfigError naming the file, the key and what was expected.
PublishedFigures load_published_figures(const std::string& path);

// The figures a suite's options name (SuiteOptions::published_figures), by default those of
// default_published_figures_path().
PublishedFigures published_figures(const SuiteOptions& o);

// zhang_wang_2024.yaml in $GUSTGUARD_REFERENCE_DIR, else in the executable's
// ../share/gustguard/reference (config::data_dir).
std::string default_published_figures_path();

}  // namespace gustguard::study::detail
