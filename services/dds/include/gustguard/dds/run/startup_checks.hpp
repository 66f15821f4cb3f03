#pragma once
// What a service refuses before any DDS entity exists, each with a message on stderr naming the
// service and exit code 2 (bad input): the scenario, the run key, the QoS profile it would use.
// Each returns 0 if it may go on, else 2.
#include <string>

#include "gustguard/dds/run/command_line.hpp"

namespace gustguard::dds {

// Loads opt.scenario_path into opt.scenario: a file the loader refuses, or a scheme the services
// do not run (scenario/schemes.hpp: distributable), is refused. Then asks for DDS Security if the
// scenario does (require_dds_security).
int load_service_scenario(const std::string& name, ServiceOptions& opt);

// The run key of the environment (docs/security.md): a malformed one is refused.
int check_run_key(const std::string& name);

// --check-config: the participant's QoS profile, as checked_participant_qos() reads it.
int check_participant_profile(const std::string& name);

}  // namespace gustguard::dds
