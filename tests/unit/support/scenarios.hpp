#pragma once
// The scenarios the unit tests start from, built in one place: the loader's defaults on the
// paper's wing under a scheme, and the scenarios shipped in deploy/scenarios/.
#include <string>

#include "gustguard/scenario/scenario.hpp"
#include "paper_params.hpp"

namespace gustguard::test {

// A Scenario of the defaults, the paper's wing, flown by `scheme_name`: what the stage and rule
// tests set the keys they check on.
inline scenario::Scenario paper_scenario(const std::string& scheme_name = "indi_robust_nmpc") {
  scenario::Scenario s;
  s.params = paper_params();
  s.controller.scheme = scheme_name;
  return s;
}

// A scenario of deploy/scenarios/ by file name, loaded as the programs load it.
inline scenario::Scenario shipped_scenario(const std::string& file) {
  return scenario::load_scenario(std::string(GUSTGUARD_SOURCE_DIR) + "/deploy/scenarios/" + file);
}
// The same, cut (or run on) to `duration_s` [s].
inline scenario::Scenario shipped_scenario(const std::string& file, double duration_s) {
  scenario::Scenario s = shipped_scenario(file);
  s.duration_s = duration_s;
  return s;
}

// The headline scenario (README): INDI-coupled robust NMPC with the online bound, G = 4 m/s.
inline scenario::Scenario headline_scenario() {
  return shipped_scenario("indi_robust_nmpc_online_g4.yaml");
}
inline scenario::Scenario headline_scenario(double duration_s) {
  return shipped_scenario("indi_robust_nmpc_online_g4.yaml", duration_s);
}

}  // namespace gustguard::test
