// deploy/qos/loopback.xml: one file, two participant profiles (shared memory on and off) that
// differ in nothing else, both on 127.0.0.1 only; a service picks one by name.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <memory>
#include <string>

#include "gustguard/config/reader.hpp"
#include "gustguard/dds/run/node.hpp"
#include "system_helpers.hpp"

using namespace gg_system;
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

struct Transports {
  int udp_loopback_only = 0;  // UDPv4 descriptors whitelisted to 127.0.0.1 and nothing else
  int shm = 0;
  int other = 0;
};

Transports transports_of(const fdds::DomainParticipantQos& q) {
  Transports t;
  for (const auto& d : q.transport().user_transports) {
    if (const auto* u = dynamic_cast<const rtps::UDPv4TransportDescriptor*>(d.get())) {
      const bool lo = u->interfaceWhiteList.size() == 1 && u->interfaceWhiteList[0] == "127.0.0.1";
      (lo ? t.udp_loopback_only : t.other)++;
    } else if (dynamic_cast<const rtps::SharedMemTransportDescriptor*>(d.get()) != nullptr) {
      t.shm++;
    } else {
      t.other++;
    }
  }
  return t;
}

fdds::DomainParticipantQos profile_qos(const std::string& name) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  EXPECT_EQ(f->load_XML_profiles_file(source_path("deploy/qos/loopback.xml")),
            ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos q;
  EXPECT_EQ(f->get_participant_qos_from_profile(name, q), ReturnCode_t::RETCODE_OK) << name;
  return q;
}

}  // namespace

TEST(Qos, ParticipantProfilesDifferOnlyInSharedMemory) {
  fdds::DomainParticipantQos shm = profile_qos("gg.participant.loopback");
  fdds::DomainParticipantQos udp = profile_qos("gg.participant.loopback.udp");
  for (const auto* q : {&shm, &udp}) {
    EXPECT_FALSE(q->transport().use_builtin_transports);
    // Discovery only to 127.0.0.1, never multicast.
    const auto& b = q->wire_protocol().builtin;
    EXPECT_TRUE(b.metatrafficMulticastLocatorList.empty());
    ASSERT_FALSE(b.initialPeersList.empty());
    for (const auto& l : b.initialPeersList) {
      EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::ip_to_string(l), "127.0.0.1");
    }
  }
  const Transports ts = transports_of(shm), tu = transports_of(udp);
  EXPECT_EQ(ts.udp_loopback_only, 1);
  EXPECT_EQ(ts.shm, 1);
  EXPECT_EQ(ts.other, 0);
  EXPECT_EQ(tu.udp_loopback_only, 1);
  EXPECT_EQ(tu.shm, 0);
  EXPECT_EQ(tu.other, 0);
  // Everything else is the same.
  udp.transport() = shm.transport();
  udp.name() = shm.name();
  EXPECT_TRUE(udp == shm);
}

TEST(Qos, ServiceTakesTheParticipantProfileItIsGiven) {
  const int domain = test_domain(10);
  setenv("GUSTGUARD_PARTICIPANT_PROFILE", "gg.participant.loopback.udp", 1);
  {
    gustguard::dds::Participant p(domain, "system-test-qos-udp");
    const Transports t = transports_of(p.get()->get_qos());
    EXPECT_EQ(t.shm, 0);
    EXPECT_EQ(t.udp_loopback_only, 1);
  }
  unsetenv("GUSTGUARD_PARTICIPANT_PROFILE");
  {
    gustguard::dds::Participant p(domain, "system-test-qos-default");
    const Transports t = transports_of(p.get()->get_qos());
    EXPECT_EQ(t.shm, 1);
    EXPECT_EQ(t.udp_loopback_only, 1);
  }
  setenv("GUSTGUARD_PARTICIPANT_PROFILE", "gg.participant.nowhere", 1);
  try {
    gustguard::dds::Participant p(domain, "system-test-qos-none");
    ADD_FAILURE() << "a participant profile that is not in the file was taken";
  } catch (const gustguard::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gg.participant.nowhere"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("loopback.xml"), std::string::npos) << e.what();
  }
  unsetenv("GUSTGUARD_PARTICIPANT_PROFILE");
  remove_orphan_port_files(domain);
}
