#pragma once
// A service's DDS side: the participant (from the default XML profile), typed writers and readers
// (QoS from named XML profiles, deadlines from the scenario), a waitset that wakes on data, on a
// stop request or when the status is due, and the health counters every status carries.
//
// Readers are drained either from the waitset loop on the service's own thread, or (Reader::
// on_data) inline on Fast DDS's receive thread by a handler that never waits: it takes, computes
// and writes to writers whose history cannot fill (architecture.md, "Inline handlers").
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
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

#include "gustguard/dds/deadline.hpp"
#include "gustguard/dds/guarded_type.hpp"
#include "gustguard/dds/sample_filter.hpp"
#include "gustguard/scheme/run_key.hpp"
#include "gustguard/scheme/sample_gate.hpp"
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
}  // namespace topic
std::string status_topic(const std::string& service);
inline const std::vector<std::string>& service_names() {
  static const std::vector<std::string> n = {"plant", "indi", "nmpc", "bound", "logger", "standby"};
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
  // Remote participants DDS Security refused (authentication or permissions failed) and
  // admitted; both stay 0 without security (docs/security.md).
  std::uint64_t refused_participants() const;
  std::uint64_t admitted_participants() const;
  // Whether this process holds a run key: then only writers of proven participants act.
  bool keyed() const;
  // The role the participant that owns writer `w` proved with the run key (empty optional: it
  // proved none, or is not known yet). Thread-safe (discovery runs on Fast DDS's threads).
  std::optional<std::string> proven_role(const WriterId& w) const;

  class AuthWatch;

 private:
  std::unique_ptr<AuthWatch> auth_watch_;  // outlives participant_
  fdds::DomainParticipant* participant_ = nullptr;
  std::vector<std::unique_ptr<DataHandler>> handlers_;
  std::vector<const DecodeCounter*> counters_;  // of the GuardedTypes registered here
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

// A period [s] as a DDS Duration (the declared deadline QoS, deadline.hpp).
Duration to_duration(double seconds);

template <class Msg, class PubSub>
class Writer {
 public:
  // `deadline`: the offered deadline, counted by write() (deadline.hpp).
  Writer(Participant& p, const std::string& topic_name, const std::string& profile,
         Deadline deadline = {})
      : topic_name_(topic_name), deadline_(deadline.period_s) {
    fdds::DataWriterQos q = p.writer_qos(profile);
    if (deadline.declare && deadline.period_s > 0.0)
      q.deadline().period = to_duration(deadline.period_s);
    fdds::Topic* t = p.topic(topic_name, fdds::TypeSupport(new GuardedType<PubSub, Msg>()));
    writer_ = p.publisher()->create_datawriter(t, q);
    if (writer_ == nullptr) throw std::runtime_error("cannot create writer on " + topic_name);
  }
  // Drops what is still unacknowledged before the participant deletes the writer: at the end of
  // a run everything is acknowledged already (the services wait for it); after a stop, Fast DDS
  // 2.9 released a large unacknowledged history one sample at a time while its heartbeat event
  // built GAPs for the holes this left, each under the writer's lock, and a stopped lockstep
  // plant hung in its participant's deletion for more than 30 s (gdb: RTPSWriter::deinit against
  // StatefulWriter::add_gaps_for_holes_in_history_).
  ~Writer() {
    size_t removed = 0;
    if (writer_ != nullptr) writer_->clear_history(&removed);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  Writer(Writer&&) = delete;
  const std::string& topic_name() const { return topic_name_; }
  // Writes msg; false (logged by the caller) if Fast DDS refused it.
  bool write(Msg& msg) {
    const bool ok = writer_->write(&msg);
    if (ok) {
      ++written_;
      if (deadline_.enabled()) deadline_.sample(wall_ns());
    }
    return ok;
  }
  int matched() const {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  // Until every matched reader acknowledged every sample (reliable), at most `timeout`.
  bool wait_acked(std::chrono::milliseconds timeout) {
    const Duration d(static_cast<int32_t>(timeout.count() / 1000),
                     static_cast<uint32_t>((timeout.count() % 1000) * 1000000));
    return writer_->wait_for_acknowledgments(d) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  // Offered-deadline misses so far: periods between writes, and since the last one.
  std::uint64_t deadline_misses() const { return deadline_.misses(wall_ns()); }
  // The run is over: the silence after the last sample is not a miss of the run.
  void end_deadline_count() { deadline_.end(wall_ns()); }
  std::uint64_t written() const { return written_; }
  fdds::DataWriter* get() const { return writer_; }

 private:
  std::string topic_name_;
  fdds::DataWriter* writer_ = nullptr;
  std::uint64_t written_ = 0;
  DeadlineMonitor deadline_;
};

template <class Msg, class PubSub>
class Reader {
 public:
  // every_nth > 1: only samples with seq % every_nth == 0 (and the end-of-run marker) reach this
  // reader, filtered on the writer's side (sample_filter.hpp); for Header-first types.
  // `deadline`: the requested deadline, counted by take() from each sample's reception time
  // (deadline.hpp).
  Reader(Participant& p, const std::string& topic_name, const std::string& profile,
         Deadline deadline = {}, long every_nth = 1)
      : participant_(&p), topic_name_(topic_name), deadline_(deadline.period_s) {
    fdds::DataReaderQos q = p.reader_qos(profile);
    // Every payload, whatever its length, must reach the guard to be counted (guarded_type.hpp):
    // Fast DDS 2.9.1's reader history refuses a payload longer than the type, uncounted, under
    // both preallocated policies (an XML profile's default is PREALLOCATED; with_realloc too,
    // measured), and takes it under a dynamic one. Reusable: payloads are allocated while the
    // history fills, then reused.
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    if (deadline.declare && deadline.period_s > 0.0)
      q.deadline().period = to_duration(deadline.period_s);
    fdds::Topic* t = p.topic(topic_name, fdds::TypeSupport(new GuardedType<PubSub, Msg>()));
    decode_ = p.decode_counter(t);
    fdds::TopicDescription* d = t;
    if (every_nth > 1) d = every_nth_topic(p.get(), t, every_nth);
    // The listener from the start, so that no match is missed; data only once on_data() asks.
    handler_ = participant_->make_handler();
    reader_ =
        p.subscriber()->create_datareader(d, q, handler_, fdds::StatusMask::subscription_matched());
    if (reader_ == nullptr) throw std::runtime_error("cannot create reader on " + topic_name);
    // Data only: Fast DDS's own deadline status is not used (deadline.hpp), so it never wakes
    // the waitset.
    reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  }
  ~Reader() { stop_handler(); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  const std::string& topic_name() const { return topic_name_; }
  fdds::Condition& condition() { return reader_->get_statuscondition(); }
  // Runs `f` on Fast DDS's receive thread whenever data arrives, instead of waking a waitset (do
  // not attach condition() then). `f` drains the reader with take() and must never wait. Set it
  // before the service reports ready: a sample already queued wakes nobody until the next one.
  // Fast DDS holds the reader's lock while `f` runs, so a lock `f` takes must never be held by a
  // thread while it calls into this reader (take, matched).
  void on_data(std::function<void()> f) {
    handler_->set(std::move(f));
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched();
    reader_->set_listener(handler_, mask);
  }
  // Waits for a running handler; none runs after (the service's members it uses may go next).
  void stop_handler() { handler_->set(nullptr); }
  // Takes the next sample with valid data; false when none is left. Call until false on every
  // wake-up: the data-available status is reset by a take, not by the last one.
  // `from`: the writer of the sample taken (WriterId).
  bool take(Msg& out, std::uint64_t* receipt_ns = nullptr, WriterId* from = nullptr) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (from != nullptr) *from = writer_id(info.publication_handle);
      taken_.fetch_add(1, std::memory_order_relaxed);
      if (receipt_ns != nullptr) *receipt_ns = wall_ns();
      if (deadline_.enabled()) {
        // When the sample arrived, not when the service took it (Fast DDS fills it, wall clock).
        const std::int64_t rx = info.reception_timestamp.to_ns();
        deadline_.sample(rx > 0 ? static_cast<std::uint64_t>(rx) : wall_ns());
      }
      return true;
    }
    return false;
  }
  int matched() const {
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  // The writers matched now (thread-safe), and how many matched writers went away so far.
  std::vector<WriterId> matched_writers() const { return handler_->writers(); }
  std::uint64_t writers_lost() const { return handler_->lost(); }
  // Requested-deadline misses so far: periods between the samples taken, and since the last.
  std::uint64_t deadline_misses() const { return deadline_.misses(wall_ns()); }
  // As Writer::end_deadline_count.
  void end_deadline_count() { deadline_.end(wall_ns()); }
  std::uint64_t taken() const { return taken_.load(std::memory_order_relaxed); }
  // Samples of this reader's topic type that the participant could not decode (dropped by Fast
  // DDS, never taken).
  std::uint64_t undecodable() const { return decode_ != nullptr ? decode_->count() : 0; }
  fdds::DataReader* get() const { return reader_; }
  const Participant& participant() const { return *participant_; }

 private:
  Participant* participant_;
  const DecodeCounter* decode_ = nullptr;
  std::string topic_name_;
  fdds::DataReader* reader_ = nullptr;
  DataHandler* handler_ = nullptr;
  std::atomic<std::uint64_t> taken_{0};
  DeadlineMonitor deadline_;
};

using StateWriter = Writer<msg::State, msg::StatePubSubType>;
using StateReader = Reader<msg::State, msg::StatePubSubType>;
using TruthWriter = Writer<msg::Truth, msg::TruthPubSubType>;
using TruthReader = Reader<msg::Truth, msg::TruthPubSubType>;
using PlanWriter = Writer<msg::Plan, msg::PlanPubSubType>;
using PlanReader = Reader<msg::Plan, msg::PlanPubSubType>;
using CommandWriter = Writer<msg::Command, msg::CommandPubSubType>;
using CommandReader = Reader<msg::Command, msg::CommandPubSubType>;
using ResidueWriter = Writer<msg::Residue, msg::ResiduePubSubType>;
using ResidueReader = Reader<msg::Residue, msg::ResiduePubSubType>;
using BoundWriter = Writer<msg::Bound, msg::BoundPubSubType>;
using BoundReader = Reader<msg::Bound, msg::BoundPubSubType>;
using EstimateWriter = Writer<msg::Estimate, msg::EstimatePubSubType>;
using EstimateReader = Reader<msg::Estimate, msg::EstimatePubSubType>;

// Health counters every status sample carries (ServiceHealth).
struct Health {
  ServiceState state = ServiceState::kStarting;
  long long last_seq = -1;
  std::uint64_t samples_in = 0, samples_out = 0, rejected = 0, deadline_misses = 0, fallbacks = 0;
};

// The waitset loop's frame: participant, stop guard, status timer.
class Node {
 public:
  Node(const std::string& service, int domain, Clock clock);
  ~Node();

  const std::string& service() const { return service_; }
  Clock clock() const { return clock_; }
  Participant& participant() { return *participant_; }
  Health& health() { return health_; }

  void attach(fdds::Condition& c);
  // Thread-safe, async-signal context excluded (the signal thread calls it).
  void request_stop();
  bool stop_requested() const { return stop_.load(); }

  // Blocks until an attached condition triggers, a stop is requested or `max` elapses; calls the
  // status publisher when a second has passed since the last status. Returns !stop_requested().
  bool wait(std::chrono::nanoseconds max = std::chrono::milliseconds(200));

  // The service's status publisher: called once a second from wait() and by publish_status().
  void set_status_publisher(std::function<void()> f) { publish_status_ = std::move(f); }
  void publish_status();
  void set_state(ServiceState s);  // publishes at each transition
  void fill(msg::ServiceHealth& h) const;

  double uptime_s() const;

 private:
  std::string service_;
  Clock clock_;
  std::unique_ptr<Participant> participant_;
  fdds::GuardCondition stop_guard_;
  fdds::WaitSet waitset_;
  std::atomic<bool> stop_{false};
  Health health_;
  std::function<void()> publish_status_;
  std::chrono::steady_clock::time_point start_, last_status_;
};

// A service's input: inline, `work` runs on Fast DDS's receive thread under the service's mutex
// `m` whenever `reader` has data (Reader::on_data; `work` takes only this reader: Fast DDS holds
// that reader's lock around it); otherwise the reader wakes the node's waitset and the service's
// loop takes it.
template <class R>
void serve(Node& node, R& reader, bool inline_handler, std::mutex& m, std::function<void()> work) {
  if (!inline_handler) {
    node.attach(reader.condition());
    return;
  }
  reader.on_data([&m, work = std::move(work)] {
    std::lock_guard<std::mutex> l(m);
    work();
  });
}

// A status writer for one service's status type (reliable, transient-local, keep-last 1, so a
// late reader, the plant's start barrier or gustguard-top, sees the newest one).
template <class Msg, class PubSub>
using StatusWriter = Writer<Msg, PubSub>;
template <class Msg, class PubSub>
StatusWriter<Msg, PubSub> make_status_writer(Node& n) {
  return StatusWriter<Msg, PubSub>(n.participant(), status_topic(n.service()), kStatusProfile);
}

// Fills a Header (version, seq, tick, simulated time; publish_ns now).
void stamp(msg::Header& h, long long seq, long long tick, double sim_time_s,
           std::uint32_t flags = 0);

// Command authority (scheme::WriterGate): may the sample `reader` took from `from` act? Asks the
// reader for its matched writers only when `from` holds no place.
// With a run key, only writers whose participant proved one of the gate's roles.
template <class R>
bool admitted(scheme::WriterGate& gate, const R& reader, const WriterId& from) {
  const double now_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  const Participant& p = reader.participant();
  if (p.keyed())
    return gate.admits_proven(from, now_s, [&](const WriterId& w) { return p.proven_role(w); });
  return gate.admits(from, now_s, [&] { return reader.matched_writers(); });
}

}  // namespace gustguard::dds
