#pragma once
// Which received samples may act on the wing (docs/architecture.md, "Authority"): one written by a
// writer of this run, at a tick the run can be at. The services ask these rules about every
// control sample they take; DDS only tells them who wrote it (an opaque 16-byte writer id, the
// DDS GUID) and which writers their reader has matched.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace gustguard::scheme {

using WriterId = std::array<std::uint8_t, 16>;

// The writers of one input a run has: `expected` of them (1, or the NMPC workers for plans). A
// sample's writer is admitted if it holds a place. A matched writer takes a free place with its
// first valid sample (the services of the run write first: a stranger's undecodable payloads
// never reach the gate), or the place of a writer that has been silent for `silence_s` (a
// restarted service: the dead one stays matched until its lease expires); any other writer is
// foreign, its samples counted and dropped.
// That first-come rule is what a run without a key has: a stranger that writes first, or while a
// service is dead or silent, takes its place. With a run key (run_key.hpp; launch.sh gives one)
// the rule is admits_proven(): only a writer whose participant proved one of `roles` is admitted,
// whatever the order; `launch.sh --secure` authenticates the participants themselves
// (docs/security.md).
class WriterGate {
 public:
  WriterGate(int expected, double silence_s, std::vector<std::string> roles = {})
      : expected_(expected < 1 ? 1 : expected), silence_s_(silence_s), roles_(std::move(roles)) {}
  // The writers the reader has matched now.
  void matched(const std::vector<WriterId>& writers);
  // A sample from `w` at time now_s [s]: true if it may act. `refresh` gives the writers matched
  // now; it is called only for a writer that holds no place.
  template <class Refresh>
  bool admits(const WriterId& w, double now_s, Refresh&& refresh) {
    if (holds(w, now_s)) return true;
    matched(refresh());
    if (take_place(w, now_s)) return true;
    ++foreign_samples_;
    return false;
  }
  // With a run key: `role_of(w)` is the role w's participant proved (std::optional<std::string>,
  // empty when it proved none). A writer of one of the gate's roles is admitted, taking a place
  // at once (a restarted service's new writer replaces the one silent the longest); any other
  // sample is foreign.
  template <class RoleOf>
  bool admits_proven(const WriterId& w, double now_s, RoleOf&& role_of) {
    if (holds(w, now_s)) return true;
    const auto role = role_of(w);
    if (role && std::find(roles_.begin(), roles_.end(), *role) != roles_.end()) {
      take_proven(w, now_s);
      return true;
    }
    ++foreign_samples_;
    return false;
  }
  const std::vector<std::string>& roles() const { return roles_; }
  std::size_t admitted() const { return places_.size(); }
  std::uint64_t foreign_samples() const { return foreign_samples_; }
  std::uint64_t writers_replaced() const { return replaced_; }

 private:
  struct Place {
    WriterId w;
    double last_s = -1.0;  // [s] time of its newest sample (-1: none yet)
  };
  bool holds(const WriterId& w, double now_s);
  bool take_place(const WriterId& w, double now_s);
  void take_proven(const WriterId& w, double now_s);

  int expected_;
  double silence_s_;
  std::vector<std::string> roles_;  // the roles a proven writer of this input may have
  std::vector<Place> places_;
  std::vector<WriterId> matched_;  // as last reported, in match order
  bool started_ = false;           // a sample was admitted
  std::size_t freed_ = 0;          // places left by writers that went, not yet taken again
  std::uint64_t foreign_samples_ = 0, replaced_ = 0;
};

// The ticks (or seqs) of one input: within the run [0, last], newer than the newest accepted
// (a repeated or stale sample is dropped), and at most `max_ahead` beyond the receiver's own
// progress `now` (or the newest accepted, whichever is later): a sample from the far future is
// rejected, not adopted as the newest for the rest of the run.
class TickGate {
 public:
  enum class Verdict { kAccepted, kOutsideRun, kStale, kFarAhead };
  TickGate(long last, long max_ahead) : last_(last), max_ahead_(max_ahead) {}
  // now: the receiver's own tick (-1: it has none yet; then only the run's bounds and the newest
  // accepted sample judge).
  Verdict offer(long t, long now);
  long newest() const { return newest_; }
  std::uint64_t rejected() const { return outside_ + stale_ + far_; }
  std::uint64_t stale() const { return stale_; }
  std::uint64_t far_ahead() const { return far_; }

 private:
  long last_, max_ahead_;
  long newest_ = -1;
  std::uint64_t outside_ = 0, stale_ = 0, far_ = 0;
};
const char* to_string(TickGate::Verdict v);

}  // namespace gustguard::scheme
