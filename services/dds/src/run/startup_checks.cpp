#include "gustguard/dds/run/startup_checks.hpp"

#include <cstdio>
#include <exception>
#include <stdexcept>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "gustguard/scheme/run_key.hpp"

namespace gustguard::dds {

int load_service_scenario(const std::string& name, ServiceOptions& opt) {
  try {
    opt.scenario = scenario::load_scenario(opt.scenario_path);
    // The services host the stages of a StagedScheme; the scheme table says which schemes
    // (scenario/schemes.hpp: distributable), the others run in-process only.
    if (!scenario::scheme_info(opt.scenario).distributable) {
      std::fprintf(stderr,
                   "%s: %s: scheme '%s' runs in-process only (gustguard-sim); the services "
                   "run %s\n",
                   name.c_str(), opt.scenario_path.c_str(), opt.scenario.controller.scheme.c_str(),
                   scenario::schemes_with(&scenario::SchemeInfo::distributable).c_str());
      return 2;
    }
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not a ConfigError: still this file's fault, never a crash.
    std::fprintf(stderr, "%s: %s: %s\n", name.c_str(), opt.scenario_path.c_str(), e.what());
    return 2;
  }
  require_dds_security(opt.scenario.security.dds);
  return 0;
}

int check_run_key(const std::string& name) {
  try {
    // The run key (docs/security.md): a malformed one is bad input, before anything starts.
    (void)scheme::RunKey::from_env();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
  return 0;
}

int check_participant_profile(const std::string& name) {
  try {
    checked_participant_qos();
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
  return 0;
}

}  // namespace gustguard::dds
