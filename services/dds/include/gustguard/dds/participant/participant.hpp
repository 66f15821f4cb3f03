#pragma once
// A service's DDS participant: the participant (from the default XML profile, checked to stay on
// loopback), its topics and QoS profiles, the listener slots of inline handlers, the run key's
// proof of each remote writer's role, and the names every service agrees on (topics, profiles,
// clocks, states).

#include <array>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gustguard/dds/participant/guarded_type.hpp"
#include "gustguard/scheme/run_key.hpp"
#include "gustguard_topics.h"
#include "gustguard_topicsPubSubTypes.h"

namespace gustguard::dds {

namespace fdds = eprosima::fastdds::dds;
using Duration = eprosima::fastrtps::Duration_t;

enum class Clock { kLockstep = 0, kRealtime = 1 };
Clock parse_clock(const std::string& s);  // throws std::invalid_argument
const char* to_string(Clock c);

// Topic names (architecture.md, "Topics"); a service's status topic is status_topic(name).
namespace topic {
inline constexpr const char* kState = "gustguard/state";
inline constexpr const char* kTruth = "gustguard/truth";
inline constexpr const char* kPlan = "gustguard/plan";
inline constexpr const char* kCommand = "gustguard/command";
inline constexpr const char* kResidue = "gustguard/residue";
inline constexpr const char* kBound = "gustguard/bound";
inline constexpr const char* kEstimate = "gustguard/estimate";
inline constexpr const char* kGustReport = "gustguard/gust_report";  // gustguard-gustsensor's
}  // namespace topic
std::string status_topic(const std::string& service);
inline const std::vector<std::string>& service_names() {
  static const std::vector<std::string> n = {"plant",  "indi",    "nmpc",      "bound",
                                             "logger", "standby", "gustsensor"};
  return n;
}

// XML profile names (deploy/qos/*.xml): one per clock for the data topics, one for the logger's
// readers, one for status, one for monitors (gustguard-top).
std::string data_profile(Clock c);  // "gg.lockstep" | "gg.realtime"
// Readers of the control loop: "gg.lockstep" | "gg.realtime.control" (best effort).
std::string control_profile(Clock c);
inline constexpr const char* kLoggerProfile = "gg.logger";
inline constexpr const char* kStatusProfile = "gg.status";
inline constexpr const char* kMonitorProfile = "gg.monitor";

std::uint64_t wall_ns();  // CLOCK_REALTIME [ns]: publish stamps, comparable across hosts

// Service states published in ServiceHealth.service_state.
enum class ServiceState : std::uint16_t {
  kStarting = 0,
  kReady = 1,
  kRunning = 2,
  kFinished = 3,
  kFailed = 4
};
const char* to_string(ServiceState s);

// A writer's identity as a reader sees it: its GUID (SampleInfo::publication_handle and
// SubscriptionMatchedStatus::last_publication_handle hold the same 16 bytes).
using WriterId = std::array<std::uint8_t, 16>;
inline WriterId writer_id(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  WriterId id{};
  const auto& v = h.value;  // const: the non-const operator[] marks the handle as set
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = v[i];
  return id;
}

// The listener of one Reader: runs Reader::on_data's handler on Fast DDS's receive thread, and
// keeps the writers the reader has matched (Fast DDS 2.9's get_matched_publications is
// RETCODE_UNSUPPORTED). Owned by the Participant, so that it outlives every DataReader that may
// still call it; set(nullptr) waits for a handler that is running and no handler runs after it.
class DataHandler : public fdds::DataReaderListener {
 public:
  void set(std::function<void()> f) {
    std::lock_guard<std::mutex> l(m_);
    f_ = std::move(f);
  }
  void on_data_available(fdds::DataReader*) override {
    std::lock_guard<std::mutex> l(m_);
    if (f_) f_();
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    const WriterId id = writer_id(s.last_publication_handle);
    std::lock_guard<std::mutex> l(writers_m_);
    const auto it = std::find(writers_.begin(), writers_.end(), id);
    if (s.current_count_change > 0 && it == writers_.end()) writers_.push_back(id);
    if (s.current_count_change < 0) {
      if (it != writers_.end()) writers_.erase(it);
      ++lost_;
    }
  }
  std::vector<WriterId> writers() const {
    std::lock_guard<std::mutex> l(writers_m_);
    return writers_;
  }
  std::uint64_t lost() const {
    std::lock_guard<std::mutex> l(writers_m_);
    return lost_;
  }

 private:
  std::mutex m_;
  std::function<void()> f_;
  mutable std::mutex writers_m_;  // a lock of its own: matching runs on Fast DDS's threads
  std::vector<WriterId> writers_;
  std::uint64_t lost_ = 0;
};

// The participant QoS a Participant would be made from, after every check it makes (below);
// also what `--check-config` checks (service_main.hpp). Throws config::ConfigError.
fdds::DomainParticipantQos checked_participant_qos();

// After require_dds_security(true), checked_participant_qos() also requires the DDS Security
// properties (authentication, access control, cryptography) in the participant's profile: the
// scenario's security.dds (docs/security.md). service_main sets it.
void require_dds_security(bool on);

class Participant {
 public:
  // From the participant profile of FASTRTPS_DEFAULT_PROFILES_FILE named by the environment's
  // GUSTGUARD_PARTICIPANT_PROFILE, else from the file's default profile. Refuses (throws
  // config::ConfigError) without a file, with a file Fast DDS cannot parse, with a profile that
  // is not there, with a data profile the services use missing, and with a profile on the
  // built-in transports or with UDP on every interface: those would leave the machine.
  // `role` (a service's name: plant, indi, ...): with a run key in the environment
  // (GUSTGUARD_RUN_KEY, scheme::RunKey) the participant announces its claim to that role in its
  // USER_DATA; empty, it claims nothing. Throws std::invalid_argument on a malformed key.
  Participant(int domain, const std::string& name, const std::string& role = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }
  fdds::Publisher* publisher() const { return publisher_; }
  fdds::Subscriber* subscriber() const { return subscriber_; }
  // Registers the type on first use and creates (or finds) the topic.
  fdds::Topic* topic(const std::string& name, fdds::TypeSupport type);
  // Samples of the topics of `kind` the readers of this participant could not decode
  // (guarded_type.hpp).
  std::uint64_t undecodable(TopicKind kind) const;
  // The counter of the type registered for `topic` (nullptr if that type is not a GuardedType).
  const DecodeCounter* decode_counter(fdds::Topic* topic) const;

  fdds::DataWriterQos writer_qos(const std::string& profile) const;  // throws if absent
  fdds::DataReaderQos reader_qos(const std::string& profile) const;
  // A handler slot that lives until the participant and its readers are deleted.
  DataHandler* make_handler();
  // Remote participants DDS Security refused (authentication or permissions failed); 0
  // without security (docs/security.md).
  std::uint64_t refused_participants() const;
  // Whether this process holds a run key: then only writers of proven participants act.
  bool keyed() const;
  // The partition of this participant's writers and readers (RunKey::partition; empty: the
  // default one, readers in every one).
  const std::string& partition() const { return partition_; }
  // Moves the writers, those made already and those to come, into partition `name` (what a
  // participant that read a run's partition off discovery can do: gustguard-rogue). False if
  // Fast DDS refused.
  bool join_partition(const std::string& name);
  // The role the participant that owns writer `w` proved with the run key (empty optional: it
  // proved none, or is not known yet). Thread-safe (discovery runs on Fast DDS's threads).
  std::optional<std::string> proven_role(const WriterId& w) const;
  // The participant that owns writer `w` failed the run key's verification on discovery and a
  // sample of it failed the writer check (admitted(), admission.hpp): it is proven foreign. True if
  // it was marked now.
  bool mark_foreign_if_unproven(const WriterId& w) const;
  // Whether writer `w`'s participant is proven foreign (lock-free while none is).
  bool is_foreign(const WriterId& w) const;

  class AuthWatch;

 private:
  std::unique_ptr<AuthWatch> auth_watch_;  // outlives participant_
  fdds::DomainParticipant* participant_ = nullptr;
  std::vector<std::unique_ptr<DataHandler>> handlers_;
  std::vector<const DecodeCounter*> counters_;  // of the GuardedTypes registered here
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::string partition_;
};

// A period [s] as a DDS Duration (the declared deadline QoS, deadline.hpp).
Duration to_duration(double seconds);

}  // namespace gustguard::dds
