#pragma once
// Deadlines on the flows of a realtime run, counted by the services themselves.
//
// A deadline of period D on a flow is missed once for every D that passes without a sample
// (the DDS definition: a gap of 2.5 D is two misses). Fast DDS 2.9.1 measures it with timers whose
// interval it rounds down to whole milliseconds on every sample (DataReaderImpl and
// DataWriterImpl::deadline_timer_reschedule cast to std::chrono::milliseconds): a 15 ms deadline
// fired after 14 ms, and 1.5 ms after 1 ms (measured with gustguard-probe-deadline,
// tests/bench/probe_deadline.cpp; docs/architecture.md, "QoS"). It
// also restarts a timer on its event thread for every sample, which cost the 1 kHz state hop a
// wake-up. So the count here is ours, from the samples' own times, to the nanosecond; the DDS
// deadline QoS is declared only where a topic's contract asks for it (the plan).
#include <cmath>
#include <cstdint>
#include <mutex>

namespace gustguard::dds {

// The deadline of one flow: `period_s` between consecutive samples (0: none, as in lockstep).
// `declare`: also set it as the DDS deadline QoS, which DDS matches writers and readers on
// (offered <= requested); the count is DeadlineMonitor's either way.
struct Deadline {
  double period_s = 0.0;
  bool declare = false;
};

// Counts the misses of one flow from the times of its samples (ns, any one clock). Thread-safe:
// samples come from the thread that takes or writes, the count is read by the status publisher.
class DeadlineMonitor {
 public:
  explicit DeadlineMonitor(double period_s = 0.0)
      : period_ns_(period_s > 0.0 ? static_cast<std::uint64_t>(std::llround(period_s * 1e9)) : 0) {}
  bool enabled() const { return period_ns_ > 0; }

  // A sample at t_ns. A time before the last one (a clock step) starts the flow again from t_ns.
  void sample(std::uint64_t t_ns) {
    if (!enabled()) return;
    std::lock_guard<std::mutex> l(m_);
    if (ended_) return;
    if (have_ && t_ns > last_) committed_ += (t_ns - last_) / period_ns_;
    last_ = t_ns;
    have_ = true;
  }

  // Misses so far, counting the periods that have passed since the last sample (a flow that
  // stopped goes on missing). None before the first sample.
  std::uint64_t misses(std::uint64_t now_ns) const {
    std::lock_guard<std::mutex> l(m_);
    if (ended_ || !have_ || now_ns <= last_) return committed_;
    return committed_ + (now_ns - last_) / period_ns_;
  }

  // The run is over at now_ns: the periods missed until then count (a flow that stopped during the
  // run, a worker that died, stays missed), and the silence after it is not a miss of the run.
  void end(std::uint64_t now_ns) {
    std::lock_guard<std::mutex> l(m_);
    if (ended_) return;
    if (have_ && now_ns > last_) committed_ += (now_ns - last_) / period_ns_;
    ended_ = true;
  }

 private:
  std::uint64_t period_ns_;
  mutable std::mutex m_;
  std::uint64_t last_ = 0;
  std::uint64_t committed_ = 0;
  bool have_ = false;
  bool ended_ = false;
};

}  // namespace gustguard::dds
