#pragma once
// The scheme table: every control scheme a scenario may name in controller.scheme, with the
// properties the loader's checks, the services, the stages and docs/scenario.md read from it. A
// scheme is declared here once (libs/scenario/src/schemes.cpp); libs/scheme builds the class
// its entry names (scheme::make_scheme), and its own keys are entries of the key table whose
// rule is this scheme (libs/scenario/src/keys.cpp). docs/extending.md.
#include <string>
#include <vector>

namespace gustguard::scenario {

struct Scenario;

// The class libs/scheme builds for a scheme (scheme::make_scheme).
enum class SchemeClass {
  kOpenLoop,    // no controller: beta_c = 0
  kStaged,      // scheme::StagedScheme: the INDI, NMPC and bound stages; a plan drives the flap
  kPitchDamper  // scheme::PitchDamper
};

struct SchemeInfo {
  const char* name;
  SchemeClass builds;
  // The services host it (gustguard-plant, -indi, -nmpc, -bound, -logger; deploy/launch.sh);
  // otherwise it runs in-process only (gustguard-sim and the suites).
  bool distributable;
  // INDI's residue and disturbance estimate reach the worker: controller.wbar may be `online`
  // and controller.model_correction.law `rls`.
  bool indi_coupled;
  // The NMPC without a bound: controller.wbar must be 0 (robust_nmpc is the one with a bound).
  bool nominal;
  // The worker predicts with INDI's disturbance estimate of the tick (the estimate topic).
  bool uses_estimate;
  // INDI adds its disturbance estimate to the plan's input (docs/indi.md).
  bool indi_compensates;
  // Needs the gust sensor sensors.gust_preview describes (and only it may have one).
  bool needs_preview;
  const char* help;  // one line for docs/scenario.md

  bool staged() const { return builds == SchemeClass::kStaged; }  // needs a plan
};

// Every scheme, in the order controller.scheme's error lists them.
const std::vector<SchemeInfo>& schemes();
// The entry of `name`; throws std::invalid_argument if no scheme has that name (a loaded
// scenario always names one).
const SchemeInfo& scheme_info(const std::string& name);
const SchemeInfo& scheme_info(const Scenario& s);
// The names of the schemes with property `p` ("a, b or c"), for messages and docs.
std::string schemes_with(bool SchemeInfo::*p);

}  // namespace gustguard::scenario
