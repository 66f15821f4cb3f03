#include "gustguard/scheme/sample_gate.hpp"

#include <algorithm>

namespace gustguard::scheme {

void WriterGate::matched(const std::vector<WriterId>& writers) {
  // Writers that went leave their place.
  const std::size_t before = places_.size();
  places_.erase(std::remove_if(places_.begin(), places_.end(),
                               [&](const Place& p) {
                                 return std::find(writers.begin(), writers.end(), p.w) ==
                                        writers.end();
                               }),
                places_.end());
  freed_ += before - places_.size();
  matched_ = writers;
}

bool WriterGate::holds(const WriterId& w, double now_s) {
  for (Place& p : places_) {
    if (p.w == w) {
      p.last_s = now_s;
      started_ = true;
      return true;
    }
  }
  return false;
}

bool WriterGate::take_place(const WriterId& w, double now_s) {
  if (holds(w, now_s)) return true;
  if (std::find(matched_.begin(), matched_.end(), w) == matched_.end()) return false;
  if (static_cast<int>(places_.size()) < expected_) {
    if (freed_ > 0) {  // the place of a writer that went
      --freed_;
      ++replaced_;
    }
    places_.push_back({w, now_s});
    started_ = true;
    return true;
  }
  // The place of the writer silent the longest, if longer than silence_s.
  Place* oldest = nullptr;
  for (Place& p : places_) {
    if (p.last_s >= 0 && now_s - p.last_s > silence_s_ && (!oldest || p.last_s < oldest->last_s))
      oldest = &p;
  }
  if (oldest == nullptr) return false;
  *oldest = {w, now_s};
  ++replaced_;
  return true;
}

void WriterGate::take_proven(const WriterId& w, double now_s) {
  started_ = true;
  if (static_cast<int>(places_.size()) < expected_) {
    places_.push_back({w, now_s});
    return;
  }
  auto oldest =
      std::min_element(places_.begin(), places_.end(),
                       [](const Place& a, const Place& b) { return a.last_s < b.last_s; });
  *oldest = {w, now_s};
  ++replaced_;
}

TickGate::Verdict TickGate::offer(long t, long now) {
  if (t < 0 || t > last_) {
    ++outside_;
    return Verdict::kOutsideRun;
  }
  if (t <= newest_) {
    ++stale_;
    return Verdict::kStale;
  }
  const long ref = std::max(now, newest_);
  if (ref >= 0 && t > ref + max_ahead_) {
    ++far_;
    return Verdict::kFarAhead;
  }
  newest_ = t;
  return Verdict::kAccepted;
}

const char* to_string(TickGate::Verdict v) {
  switch (v) {
    case TickGate::Verdict::kAccepted:
      return "accepted";
    case TickGate::Verdict::kOutsideRun:
      return "outside the run";
    case TickGate::Verdict::kStale:
      return "repeated or stale";
    case TickGate::Verdict::kFarAhead:
      return "too far ahead of the run";
  }
  return "?";
}

}  // namespace gustguard::scheme
