#include "gustguard/scenario/schemes.hpp"

#include <stdexcept>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scenario {

// The one place a scheme is declared (docs/extending.md). Its own keys are the entries of
// keys.cpp whose rule names it; a scheme of a new class adds its SchemeClass and one case in
// libs/scheme/src/registry.cpp.
const std::vector<SchemeInfo>& schemes() {
  using C = SchemeClass;
  // name, builds, distributable, indi_coupled, nominal, uses_estimate, indi_compensates,
  // needs_preview, help
  static const std::vector<SchemeInfo> t = {
      {"open_loop", C::kOpenLoop, true, false, false, false, false, false,
       "no controller: the flap stays at 0"},
      {"nmpc", C::kStaged, true, false, true, false, false, false,
       "the nominal NMPC (no bound on the disturbance)"},
      {"robust_nmpc", C::kStaged, true, false, false, false, false, false,
       "the NMPC with constraints tightened by the offline bound controller.wbar"},
      {"indi_robust_nmpc", C::kStaged, true, true, false, false, true, false,
       "the robust NMPC with INDI adding its disturbance estimate to the plan's input; its "
       "bound is the residue INDI leaves"},
      {"disturbance_aware_nmpc", C::kStaged, true, true, false, true, true, false,
       "indi_robust_nmpc whose prediction carries INDI's estimate by a law "
       "(controller.disturbance_aware_nmpc.law)"},
      // Distributable with gustguard-gustsensor carrying the gust sensor's reports over DDS.
      {"preview_nmpc", C::kStaged, true, true, false, true, true, true,
       "the disturbance-aware NMPC predicting with the gust sensor's preview "
       "(sensors.gust_preview) where it reaches"},
      {"pitch_damper", C::kPitchDamper, false, false, false, false, false, false,
       "beta_c = -(k_alpha alpha + k_alphadot alphadot), clamped: the smallest scheme "
       "(docs/extending.md)"},
  };
  return t;
}

const SchemeInfo& scheme_info(const std::string& name) {
  for (const SchemeInfo& e : schemes()) {
    if (name == e.name) return e;
  }
  throw std::invalid_argument("no control scheme named '" + name + "' is declared");
}

const SchemeInfo& scheme_info(const Scenario& s) { return scheme_info(s.controller.scheme); }

std::string schemes_with(bool SchemeInfo::*p) {
  std::vector<const char*> names;
  for (const SchemeInfo& e : schemes()) {
    if (e.*p) names.push_back(e.name);
  }
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    out += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    out += names[i];
  }
  return out;
}

bool Scenario::closed_loop() const { return scheme_info(*this).builds != SchemeClass::kOpenLoop; }

bool Scenario::uses_estimate() const {
  return scheme_info(*this).uses_estimate || controller.model_correction.on();
}

}  // namespace gustguard::scenario
