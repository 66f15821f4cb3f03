#include "gustguard/scheme/plan_holder.hpp"

#include <algorithm>
#include <limits>

namespace gustguard::scheme {

const char* to_string(PlanOffer o) {
  switch (o) {
    case PlanOffer::kAccepted:
      return "accepted";
    case PlanOffer::kUnusable:
      return "unusable";
    case PlanOffer::kRepeat:
      return "repeated or out of order";
    case PlanOffer::kUnknownSource:
      return "unknown source";
  }
  return "?";
}

PlanHolder::PlanHolder(const Options& o)
    : src_(static_cast<size_t>(std::max(1, o.sources))),
      period_(std::max(1, o.period_ticks)),
      lag_(o.takeover_lag_ticks > 0 ? o.takeover_lag_ticks : 2L * std::max(1, o.period_ticks)),
      age_indexed_(o.age_indexed),
      stall_patience_s_(o.stall_patience_s),
      lost_patience_s_(o.lost_patience_s) {}

PlanOffer PlanHolder::offer(const nmpc::Plan& p, int source) {
  if (source < 0 || source >= sources()) return PlanOffer::kUnknownSource;
  Source& s = src_[static_cast<size_t>(source)];
  if (p.tick <= s.newest) return PlanOffer::kRepeat;
  s.newest = p.tick;
  s.alive = true;
  if (!p.usable()) {
    ++unusable_;
    return PlanOffer::kUnusable;
  }
  if (s.count == kMaxPending) {
    // More plans ahead than the ring holds: the oldest comes into force early.
    s.plan = s.pending[static_cast<size_t>(s.first)];
    s.has_usable = true;
    s.first = (s.first + 1) % kMaxPending;
    --s.count;
  }
  s.pending[static_cast<size_t>((s.first + s.count) % kMaxPending)] = p;
  ++s.count;
  return PlanOffer::kAccepted;
}

void PlanHolder::take_over_from(int to) {
  if (to == owner_) return;
  owner_ = to;
  ++takeovers_;
}

void PlanHolder::set_alive(int source, bool alive) {
  if (source < 0 || source >= sources()) return;
  Source& s = src_[static_cast<size_t>(source)];
  if (s.alive && !alive) ++lost_;
  s.alive = alive;
  if (alive || source != owner_) return;
  // The owner is gone: the live source with the newest plan (the lowest rank among equals).
  int best = -1;
  for (int i = 0; i < sources(); ++i) {
    const Source& s = src_[static_cast<size_t>(i)];
    if (s.alive && (best < 0 || s.newest > src_[static_cast<size_t>(best)].newest)) best = i;
  }
  if (best >= 0) take_over_from(best);
}

bool PlanHolder::lockstep_ready(long need_tick, double now_s) {
  for (;;) {
    const Source& o = src_[static_cast<size_t>(owner_)];
    if (o.alive && o.newest >= need_tick) break;
    if (!o.alive) {
      // The owner was given up and no live source took over: nobody to wait for.
      bool any = false;
      for (const Source& s : src_) any = any || s.alive;
      if (!any) break;
      set_alive(owner_, false);  // moves ownership to a live source
      continue;
    }
    if (waiting_for_ != need_tick) {
      waiting_for_ = need_tick;
      waiting_since_ = now_s;
    }
    bool other_has = false;
    for (int i = 0; i < sources(); ++i) {
      const Source& s = src_[static_cast<size_t>(i)];
      other_has = other_has || (i != owner_ && s.alive && s.newest >= need_tick);
    }
    const double waited = now_s - waiting_since_;
    if (waited < (other_has ? stall_patience_s_ : lost_patience_s_)) return false;
    set_alive(owner_, false);
  }
  waiting_for_ = -1;
  return true;
}

PlanUse PlanHolder::use(long k) {
  // The lag rule: the owner missed plans that a live source delivered.
  const long own = owner_newest_tick();
  int best = owner_;
  for (int i = 0; i < sources(); ++i) {
    const Source& s = src_[static_cast<size_t>(i)];
    if (i == owner_ || !s.alive || s.newest < own + lag_) continue;
    if (best == owner_ || s.newest > src_[static_cast<size_t>(best)].newest) best = i;
  }
  take_over_from(best);

  // Plans whose tick has come are in force (every source: a standby's stays ready).
  for (Source& s : src_) {
    // The newest of those whose tick has come; the first plan of all before its tick.
    while (s.count > 0 && (s.pending[static_cast<size_t>(s.first)].tick <= k || !s.has_usable)) {
      std::swap(s.plan, s.pending[static_cast<size_t>(s.first)]);
      s.first = (s.first + 1) % kMaxPending;
      --s.count;
      s.has_usable = true;
    }
  }
  PlanUse u;
  u.source = owner_;
  const Source& o = src_[static_cast<size_t>(owner_)];
  if (!o.has_usable) return u;
  u.plan = &o.plan;
  const long age = k - o.plan.tick;
  // Ahead of its tick and nothing else in force (the first plan): used from its first step.
  u.behind = age < 0;
  // Bounded so that it fits the int of a command sample whatever ticks the plans carried.
  u.age = std::clamp<long>(age, 0, std::numeric_limits<int>::max());
  u.shifted = u.age > k % period_;
  u.step = static_cast<int>(age_indexed_ ? u.age : std::min<long>(u.age, k % period_));
  return u;
}

}  // namespace gustguard::scheme
