#pragma once
// The residue bound a solve is tightened with (docs/nmpc.md, "Tightened constraints"): the
// scenario's offline value, or online the newest bound the monitor published (in lockstep that of
// tick k-1), and the configured initial value before tick 1 or before any bound has come. The
// in-process StagedScheme and the NMPC worker choose it here.
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scheme {

class BoundChoice {
 public:
  explicit BoundChoice(const scenario::Scenario& s)
      : online_(s.controller.wbar_online),
        offline_(s.controller.wbar),
        initial_(s.bound.initial_wbar) {}

  bool online() const { return online_; }
  // Bound "-1": what a solve uses before the monitor has published one. [rad/s^2]
  double initial() const { return initial_; }

  // The bound published after residue `tick`; only a newer tick replaces the one held. False
  // when it was not newer.
  bool offer(long tick, double wbar) {
    if (tick <= newest_tick_) return false;
    newest_tick_ = tick;
    newest_ = wbar;
    return true;
  }
  long newest_tick() const { return newest_tick_; }  // -1: none yet

  // The bound of a solve at tick k. [rad/s^2]
  double for_solve(long k) const {
    if (!online_) return offline_;
    return k >= 1 && newest_tick_ >= 0 ? newest_ : initial_;
  }

 private:
  bool online_;
  double offline_;  // [rad/s^2]
  double initial_;  // [rad/s^2]
  long newest_tick_ = -1;
  double newest_ = 0.0;  // [rad/s^2]
};

}  // namespace gustguard::scheme
