#pragma once
// Which plan drives a tick, and how old it is: the newest usable plan of the worker that owns the
// plan stream (docs/architecture.md, "One control tick" and "Standby worker"). The in-process
// StagedScheme and the indi service hold their plans here, and nowhere else.
//
// Workers are plan sources ranked 0 (primary), 1, ... (standbys). Exactly one source, the owner,
// drives indi at any tick; the others' plans are kept ready. The owner starts as source 0 and
// stays the owner while it delivers: ownership moves only when the owner is lost (its writer gone)
// or falls behind another source by `takeover_lag_ticks` (it missed plans the other delivered), to
// the source with the newest plan. A source that comes back does not take ownership back by
// itself, so a restarted worker (which starts cold) never replaces a standby that solved every
// tick. In lockstep indi waits for the owner's plan k, so the lag rule never fires there and the
// run stays deterministic.
//
// A plan applies from its tick on: one that comes before its tick (the worker solved from the
// state it predicted over its delay, docs/latency.md) waits until then, while the source's
// previous plan goes on. Up to kMaxPending plans of a source wait at once: with a lead of two
// ticks or more the next plan comes before the last one's tick, and each must still come into
// force on its own tick (a single slot would hand the newest on and never apply any). At tick k the
// plan is applied at step k - tick (its age), or, with latency compensation off, at the step the
// schedule gives (k mod plan period), as if every plan arrived at once.
#include <array>
#include <cstdint>
#include <vector>

#include "gustguard/nmpc/plan.hpp"

namespace gustguard::scheme {

enum class PlanOffer {
  kAccepted,       // the newest usable plan of its source
  kUnusable,       // a failed solve: the source is alive, its last usable plan goes on
  kRepeat,         // not newer than the source's newest plan (repeated or out of order): dropped
  kUnknownSource,  // not a source of this run: dropped
};
const char* to_string(PlanOffer o);

// The plan for one tick.
struct PlanUse {
  const nmpc::Plan* plan = nullptr;  // the owner's newest usable plan; null: none yet
  long age = 0;                      // [ticks] k - plan->tick (0 when behind)
  bool behind = false;   // realtime: the plan was solved from a later state than tick k's
  bool shifted = false;  // older than the lockstep order would use (age > k % plan period)
  int step = 0;          // the plan's step to apply (u*_step, x*_{step+1})
  int source = 0;        // the owner
};

class PlanHolder {
 public:
  struct Options {
    int sources = 1;       // workers whose plans may drive indi
    int period_ticks = 1;  // the worker solves every period_ticks ticks
    // The owner loses the stream when another source's newest plan is this many ticks newer
    // than its own (0: 2 periods, so that two workers publishing at the same phase do not trade
    // the stream back and forth on arrival order).
    long takeover_lag_ticks = 0;
    // realtime.latency_compensation: the step applied is the plan's age (true), or the step the
    // schedule gives (false).
    bool age_indexed = true;
    // Lockstep: indi waits for the owner's plan of the tick; it gives the owner up when that plan
    // has not come after `stall_patience_s` while another live source has delivered it, or after
    // `lost_patience_s` when none has (then the ticks go on without waiting, in the degraded mode,
    // until a source delivers again). [s of wall clock]
    double stall_patience_s = 0.5;
    double lost_patience_s = 2.0;
  };
  explicit PlanHolder(const Options& o);

  // A validated plan from `source` (which is alive again if it was given up).
  PlanOffer offer(const nmpc::Plan& p, int source);
  // The source's writer is gone (or back): ownership moves at once from a lost owner.
  void set_alive(int source, bool alive);

  // The plan for tick k. Applies the lag rule first, so it may move ownership.
  PlanUse use(long k);

  // Lockstep: may a tick that needs plan `need_tick` be commanded at wall time `now_s`? True once
  // the owner delivered it; false while waiting for it; gives the owner up by the patience rule
  // above (which may move ownership, or leave no live source: then true).
  bool lockstep_ready(long need_tick, double now_s);
  bool alive(int source) const { return src_[static_cast<size_t>(source)].alive; }
  std::uint64_t sources_lost() const { return lost_; }

  int owner() const { return owner_; }
  // Newest tick the owner delivered a plan for, usable or not (lockstep: has plan k come?); -1.
  long owner_newest_tick() const { return src_[static_cast<size_t>(owner_)].newest; }
  long newest_tick(int source) const { return src_[static_cast<size_t>(source)].newest; }
  int sources() const { return static_cast<int>(src_.size()); }
  std::uint64_t takeovers() const { return takeovers_; }
  std::uint64_t unusable() const { return unusable_; }

 private:
  static constexpr int kMaxPending = 8;  // [plans] a lead of up to 8 ticks
  struct Source {
    long newest = -1;  // newest plan tick received
    bool has_usable = false;
    bool alive = true;
    nmpc::Plan plan;  // the usable plan in force
    // Usable plans not yet in force (their ticks ahead), oldest first, in a ring: no allocation.
    std::array<nmpc::Plan, kMaxPending> pending;
    int first = 0, count = 0;
  };
  void take_over_from(int to);

  std::vector<Source> src_;
  int period_;
  long lag_;
  bool age_indexed_;
  double stall_patience_s_, lost_patience_s_;
  int owner_ = 0;
  std::uint64_t takeovers_ = 0, unusable_ = 0, lost_ = 0;
  long waiting_for_ = -1;     // the plan tick indi waits for in lockstep (-1: none)
  double waiting_since_ = 0;  // [s] when that wait began
};

}  // namespace gustguard::scheme
