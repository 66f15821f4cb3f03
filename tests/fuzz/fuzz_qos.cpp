// libFuzzer target over the QoS profile loading: the input is a Fast DDS XML profiles file (as
// deploy/qos/loopback.xml), loaded as every service loads it before it makes its participant
// (dds::checked_participant_qos: Fast DDS's XML parser, the participant profile asked for, the
// transport checks, the data profiles the services name), with the file's default participant
// profile and with each named one of deploy/qos/. It is accepted or refused with a
// config::ConfigError; anything else is a finding. No participant is made.
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <stdlib.h>

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>

#include "fuzz_support.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/dds/run/node.hpp"

namespace fdds = eprosima::fastdds::dds;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gg_fuzz::init();
  static const bool quiet = [] {
    // Fast DDS logs every parse error; a fuzzer makes a million of them.
    fdds::Log::ClearConsumers();
    fdds::Log::SetVerbosity(fdds::Log::Kind::Error);
    return true;
  }();
  static_cast<void>(quiet);
  const std::string path = gg_fuzz::write_input(data, size, "profiles.xml");
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 1);
  // Each input on its own: Fast DDS keeps the files it parsed and the profiles they held, and
  // takes its default participant QoS from the first file only.
  eprosima::fastrtps::xmlparser::XMLProfileManager::DeleteInstance();
  auto* f = fdds::DomainParticipantFactory::get_instance();
  static_cast<void>(f->load_XML_profiles_file(path));
  static_cast<void>(f->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT));
  for (const char* profile : {"", "gg.participant.loopback", "gg.participant.loopback.udp"}) {
    setenv("GUSTGUARD_PARTICIPANT_PROFILE", profile, 1);
    try {
      static_cast<void>(gustguard::dds::checked_participant_qos());
    } catch (const gustguard::config::ConfigError&) {
    }
  }
  return 0;
}
