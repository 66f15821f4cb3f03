#pragma once
// A service's DDS frame: the participant (participant.hpp) and its writers and readers
// (endpoints.hpp), a waitset that wakes on data, on a stop request or when the status is due, the
// health counters every status carries.
//
// Readers are drained either from the waitset loop on the service's own thread, or (Reader::
// on_data) inline on Fast DDS's receive thread by a handler that never waits: it takes, computes
// and writes to writers whose history cannot fill (architecture.md, "Inline handlers").

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "gustguard/dds/io/endpoints.hpp"
#include "gustguard/dds/participant/participant.hpp"

namespace gustguard::dds {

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
  bool middleware_moved_ = false;  // middleware_threads_below_the_loop() done (threads.hpp)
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

}  // namespace gustguard::dds
