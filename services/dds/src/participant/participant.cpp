// dds::Participant: the profiles file and participant profile every service loads and checks,
// DDS Security's requirement, the run key's claims (docs/security.md), and the entities a
// participant makes.
#include "gustguard/dds/participant/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "gustguard/config/reader.hpp"
#include "gustguard/dds/participant/sample_filter.hpp"

namespace gustguard::dds {

std::string data_profile(Clock c) { return c == Clock::kLockstep ? "gg.lockstep" : "gg.realtime"; }
std::string control_profile(Clock c) {
  return c == Clock::kLockstep ? "gg.lockstep" : "gg.realtime.control";
}

Duration to_duration(double seconds) {
  const auto sec = static_cast<int32_t>(seconds);
  const auto nsec = static_cast<uint32_t>((seconds - sec) * 1e9);
  return Duration(sec, nsec);
}

using eprosima::fastrtps::types::ReturnCode_t;

namespace {
std::string profiles_file() {
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (env != nullptr && *env != '\0') {
    if (!std::filesystem::is_regular_file(env)) {
      throw config::ConfigError(env, "", 0,
                                std::filesystem::exists(env)
                                    ? "not a file (FASTRTPS_DEFAULT_PROFILES_FILE)"
                                    : "file not found (FASTRTPS_DEFAULT_PROFILES_FILE)");
    }
    return env;
  }
  if (std::filesystem::is_regular_file("DEFAULT_FASTRTPS_PROFILES.xml"))
    return "./DEFAULT_FASTRTPS_PROFILES.xml";
  throw config::ConfigError(
      "FASTRTPS_DEFAULT_PROFILES_FILE", "", 0,
      "not set: expected a QoS profiles file (deploy/qos/loopback.xml keeps all traffic on this "
      "machine); the built-in transports would use every interface");
}

// The participant profile a service asks for by name (deploy/qos/loopback.xml lists them);
// empty: the file's default profile.
std::string participant_profile_name() {
  const char* env = std::getenv("GUSTGUARD_PARTICIPANT_PROFILE");
  return env != nullptr ? env : "";
}
}  // namespace

namespace {
std::atomic<bool> g_require_security{false};

// The three plugins of docs/security.md, each set in the participant's properties.
std::string missing_security(const fdds::DomainParticipantQos& q) {
  static const std::pair<const char*, const char*> kPlugins[] = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  std::string missing;
  for (const auto& [name, value] : kPlugins) {
    bool set = false;
    for (const auto& p : q.properties().properties())
      set = set || (p.name() == name && p.value() == value);
    if (!set) missing += std::string(missing.empty() ? "" : ", ") + name + " = " + value;
  }
  return missing;
}
}  // namespace

void require_dds_security(bool on) { g_require_security = on; }

// Counts the remote participants DDS Security refused, and logs the refusals (the first ten,
// then one in a thousand: a rogue may retry for the whole run).
class Participant::AuthWatch : public fdds::DomainParticipantListener {
 public:
  void onParticipantAuthentication(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHENTICATION_STATUS;
    if (info.status == Status::AUTHORIZED_PARTICIPANT) return;
    const std::uint64_t n = ++refused;
    if (n <= 10 || n % 1000 == 0) {
      std::ostringstream guid;
      guid << info.guid;
      spdlog::warn("DDS Security refused participant {} ({} refused so far)", guid.str(), n);
    }
  }
  // The run key's claims (scheme::RunKey): each remote participant's USER_DATA, verified
  // against its GUID prefix when it is discovered or changes its QoS.
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (!key) return;
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    scheme::ParticipantPrefix p{};
    std::copy(std::begin(info.info.m_guid.guidPrefix.value),
              std::end(info.info.m_guid.guidPrefix.value), p.begin());
    std::lock_guard<std::mutex> l(m);
    if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
      roles.erase(p);
      failed.erase(p);
      return;
    }
    const auto& ud = info.info.m_userData.data_vec();
    const std::optional<std::string> role = key->verify(std::string(ud.begin(), ud.end()), p);
    if (role) {
      roles[p] = *role;
      failed.erase(p);
      spdlog::debug("participant {} proved role {}", info.info.m_participantName.to_string(),
                    *role);
    } else {
      roles.erase(p);
      failed.insert(p);
      spdlog::debug("participant {} proved no role of this run",
                    info.info.m_participantName.to_string());
    }
  }
  std::atomic<std::uint64_t> refused{0};
  std::optional<scheme::RunKey> key;
  mutable std::mutex m;
  std::map<scheme::ParticipantPrefix, std::string> roles;  // guarded by m
  std::set<scheme::ParticipantPrefix> failed;   // discovered, their claim failed; guarded by m
  std::set<scheme::ParticipantPrefix> foreign;  // failed and wrote to us; guarded by m
  std::atomic<std::size_t> n_foreign{0};
};

bool Participant::mark_foreign_if_unproven(const WriterId& w) const {
  scheme::ParticipantPrefix p{};
  std::copy(w.begin(), w.begin() + static_cast<long>(p.size()), p.begin());
  {
    std::lock_guard<std::mutex> l(auth_watch_->m);
    if (auth_watch_->failed.count(p) == 0) return false;  // not known yet, or proved a role
  }
  {
    std::lock_guard<std::mutex> l(auth_watch_->m);
    if (!auth_watch_->foreign.insert(p).second) return false;
    auth_watch_->n_foreign.store(auth_watch_->foreign.size());
  }
  std::ostringstream s;
  for (auto b : p) s << fmt::format("{:02x}", b);
  spdlog::warn("participant {} proved no role of this run and wrote to it: proven foreign",
               s.str());
  return true;
}

bool Participant::is_foreign(const WriterId& w) const {
  if (auth_watch_->n_foreign.load() == 0) return false;  // a clean run: no lock
  scheme::ParticipantPrefix p{};
  std::copy(w.begin(), w.begin() + static_cast<long>(p.size()), p.begin());
  std::lock_guard<std::mutex> l(auth_watch_->m);
  return auth_watch_->foreign.count(p) > 0;
}

std::uint64_t Participant::refused_participants() const { return auth_watch_->refused.load(); }
bool Participant::keyed() const { return auth_watch_->key.has_value(); }
std::optional<std::string> Participant::proven_role(const WriterId& w) const {
  scheme::ParticipantPrefix p{};
  std::copy(w.begin(), w.begin() + static_cast<long>(p.size()), p.begin());
  std::lock_guard<std::mutex> l(auth_watch_->m);
  const auto it = auth_watch_->roles.find(p);
  if (it == auth_watch_->roles.end()) return std::nullopt;
  return it->second;
}

fdds::DomainParticipantQos checked_participant_qos() {
  const std::string file = profiles_file();
  auto* f = fdds::DomainParticipantFactory::get_instance();
  // load_profiles() reports success even when it could not parse the file (it then leaves Fast
  // DDS's defaults in place): parse it here first. A file parsed before is not parsed again.
  if (f->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK ||
      f->load_profiles() != ReturnCode_t::RETCODE_OK) {
    throw config::ConfigError(
        file, "", 0,
        "expected a Fast DDS XML profiles file (the parser's message is above; "
        "deploy/qos/loopback.xml is one)");
  }
  fdds::DomainParticipantQos q = f->get_default_participant_qos();
  const std::string profile = participant_profile_name();
  if (!profile.empty() &&
      f->get_participant_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK) {
    throw config::ConfigError(
        file, "", 0,
        "no <participant profile_name=\"" + profile + "\"> (GUSTGUARD_PARTICIPANT_PROFILE)");
  }
  const std::string shown = profile.empty() ? "(default)" : profile;
  if (q.transport().use_builtin_transports) {
    // Also what Fast DDS falls back to when the file has no default participant profile.
    throw config::ConfigError(file, "", 0,
                              "participant profile " + shown +
                                  ": expected <useBuiltinTransports>false</useBuiltinTransports> "
                                  "and transports of its own (the built-in ones use every "
                                  "interface)");
  }
  for (const auto& t : q.transport().user_transports) {
    const auto* udp =
        dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get());
    if (udp != nullptr && udp->interfaceWhiteList.empty()) {
      throw config::ConfigError(file, "", 0,
                                "participant profile " + shown +
                                    ": a UDPv4 transport without <interfaceWhiteList> would use "
                                    "every interface; expected the addresses it may use");
    }
  }
  if (g_require_security.load()) {
    if (const std::string m = missing_security(q); !m.empty()) {
      throw config::ConfigError(file, "", 0,
                                "participant profile " + shown +
                                    ": expected the DDS Security properties " + m +
                                    " (the scenario says security.dds: true; deploy/launch.sh "
                                    "--secure, deploy/security/secure-profile.sh)");
    }
  }
  // The data profiles the services ask for by name (node.hpp).
  eprosima::fastrtps::PublisherAttributes pub;
  eprosima::fastrtps::SubscriberAttributes sub;
  using eprosima::fastrtps::xmlparser::XMLP_ret;
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  for (const std::string& w : {data_profile(Clock::kLockstep), data_profile(Clock::kRealtime),
                               std::string(kStatusProfile)}) {
    if (XMLProfileManager::fillPublisherAttributes(w, pub, false) != XMLP_ret::XML_OK) {
      throw config::ConfigError(file, "", 0, "no <data_writer profile_name=\"" + w + "\">");
    }
  }
  for (const std::string& r : {data_profile(Clock::kLockstep), data_profile(Clock::kRealtime),
                               control_profile(Clock::kRealtime), std::string(kLoggerProfile),
                               std::string(kStatusProfile), std::string(kMonitorProfile)}) {
    if (XMLProfileManager::fillSubscriberAttributes(r, sub, false) != XMLP_ret::XML_OK) {
      throw config::ConfigError(file, "", 0, "no <data_reader profile_name=\"" + r + "\">");
    }
  }
  return q;
}

Participant::Participant(int domain, const std::string& name, const std::string& role)
    : auth_watch_(std::make_unique<AuthWatch>()) {
  const std::string file = profiles_file();
  const std::string profile = participant_profile_name();
  fdds::DomainParticipantQos q = checked_participant_qos();
  // Under DDS Security the participants are authenticated and each may write only its own
  // topics, and the GUID prefix is rederived from the identity at enable (the claim would name
  // the old one): the run key is not used.
  std::optional<scheme::RunKey> key = scheme::RunKey::from_env();
  const bool secure = missing_security(q).empty();
  if (key && secure) {
    spdlog::debug("DDS Security authenticates the participants: the run key is not used");
    key.reset();
  }
  auth_watch_->key = key;
  auto* f = fdds::DomainParticipantFactory::get_instance();
  q.name(name);
  // With a claim to make, the participant is created disabled: its GUID is fixed at creation,
  // so the claim is in its USER_DATA before its first announcement.
  const bool claim = auth_watch_->key.has_value() && !role.empty();
  fdds::DomainParticipantFactoryQos fq;
  f->get_qos(fq);
  if (claim) {
    fdds::DomainParticipantFactoryQos off = fq;
    off.entity_factory().autoenable_created_entities = false;
    f->set_qos(off);
  }
  // No status mask: the listener only hears about authentication and discovery, never a
  // reader's data.
  participant_ = f->create_participant(static_cast<fdds::DomainId_t>(domain), q, auth_watch_.get(),
                                       fdds::StatusMask::none());
  if (claim) f->set_qos(fq);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create a participant on domain " + std::to_string(domain) +
                             " from " + file +
                             (profile.empty() ? "" : " (profile " + profile + ")"));
  }
  if (claim) {
    scheme::ParticipantPrefix p{};
    const auto& g = participant_->guid().guidPrefix.value;
    std::copy(std::begin(g), std::end(g), p.begin());
    const std::string c = auth_watch_->key->claim(role, p);
    fdds::DomainParticipantQos with = q;
    with.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(c.begin(), c.end()));
    if (participant_->set_qos(with) != ReturnCode_t::RETCODE_OK ||
        participant_->enable() != ReturnCode_t::RETCODE_OK) {
      f->delete_participant(participant_);
      participant_ = nullptr;
      throw std::runtime_error("cannot announce the run key's claim of " + name);
    }
    spdlog::debug("participant '{}' claims role {} with the run key", name, role);
  }
  // Writers filter for readers that subscribe through a filtered topic (sample_filter.hpp).
  register_sample_filters(participant_);
  // With a run key, every writer and reader is in the run's partition (RunKey::partition): a
  // writer of no run, or of another, never matches the run's readers, so its samples are never
  // sent to them, whatever its rate (docs/security.md, "A stranger's flood"). Without a key the
  // readers take every partition, the default one too (an observer such as gustguard-top sees
  // any run on the domain) and the writers stay in the default one. Under DDS
  // Security everything stays in the default partition, the one the permissions grant.
  fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (auth_watch_->key) {
    partition_ = auth_watch_->key->partition();
    pq.partition().push_back(partition_.c_str());
    sq.partition().push_back(partition_.c_str());
  } else if (!secure) {
    // "*" for every named partition, "" for the default one (Fast DDS matches a writer of the
    // default partition only with a reader that names it).
    sq.partition().push_back("*");
    sq.partition().push_back("");
  }
  publisher_ = participant_->create_publisher(pq);
  subscriber_ = participant_->create_subscriber(sq);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create publisher/subscriber");
  }
  spdlog::debug("participant '{}' on domain {} (profiles {}, participant profile {})", name, domain,
                file, profile.empty() ? "default" : profile);
}

bool Participant::join_partition(const std::string& name) {
  fdds::PublisherQos q;
  publisher_->get_qos(q);
  q.partition().clear();
  q.partition().push_back(name.c_str());
  if (publisher_->set_qos(q) != ReturnCode_t::RETCODE_OK) return false;
  partition_ = name;
  return true;
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  handlers_.clear();  // no reader is left to call them
}

DataHandler* Participant::make_handler() {
  handlers_.push_back(std::make_unique<DataHandler>());
  return handlers_.back().get();
}

fdds::Topic* Participant::topic(const std::string& name, fdds::TypeSupport type) {
  if (auto* d = participant_->lookup_topicdescription(name)) {
    return dynamic_cast<fdds::Topic*>(d);
  }
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register type " + type_name);
    }
  }
  fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("cannot create topic " + name);
  if (const DecodeCounter* c = decode_counter(t)) {
    if (std::find(counters_.begin(), counters_.end(), c) == counters_.end()) counters_.push_back(c);
  }
  return t;
}

const DecodeCounter* Participant::decode_counter(fdds::Topic* topic) const {
  const fdds::TypeSupport type = participant_->find_type(topic->get_type_name());
  return dynamic_cast<const DecodeCounter*>(type.get());
}

std::uint64_t Participant::undecodable(TopicKind kind) const {
  std::uint64_t n = 0;
  for (const DecodeCounter* c : counters_) {
    if (c->kind() == kind) n += c->count();
  }
  return n;
}

fdds::DataWriterQos Participant::writer_qos(const std::string& profile) const {
  fdds::DataWriterQos q;
  if (publisher_->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK) {
    throw config::ConfigError(profiles_file(), "", 0,
                              "no <data_writer profile_name=\"" + profile + "\">");
  }
  return q;
}

fdds::DataReaderQos Participant::reader_qos(const std::string& profile) const {
  fdds::DataReaderQos q;
  if (subscriber_->get_datareader_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK) {
    throw config::ConfigError(profiles_file(), "", 0,
                              "no <data_reader profile_name=\"" + profile + "\">");
  }
  return q;
}

}  // namespace gustguard::dds
