#pragma once
// The residue bound a solve is tightened with (docs/nmpc.md, "Tightened constraints"): the
// scenario's offline value, or online the newest bound the monitor published for a tick before the
// solve's (in lockstep that of tick k-1), and the configured initial value before tick 1 or before
// any bound has come. The in-process StagedScheme and the NMPC worker choose it here.
#include <deque>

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

  // The bound published after residue `tick`; only a newer tick than the newest offered is kept.
  // False when it was not newer.
  bool offer(long tick, double wbar) {
    if (tick <= newest_tick_) return false;
    newest_tick_ = tick;
    ahead_.push_back({tick, wbar});
    return true;
  }
  long newest_tick() const { return newest_tick_; }  // -1: none yet

  // The bound of a solve at tick k (k not decreasing from call to call): the newest of a tick
  // before k. A bound of tick k or later waits for the solves after it: a standby worker that lags
  // the one indi follows receives bound k before it solves tick k, and solving with it would part
  // its plans from the other worker's. [rad/s^2]
  double for_solve(long k) {
    if (!online_) return offline_;
    while (!ahead_.empty() && ahead_.front().tick < k) {
      held_ = ahead_.front();
      ahead_.pop_front();
      has_held_ = true;
    }
    return k >= 1 && has_held_ ? held_.wbar : initial_;
  }

 private:
  bool online_;
  double offline_;  // [rad/s^2]
  double initial_;  // [rad/s^2]
  struct Bound {
    long tick = -1;
    double wbar = 0.0;  // [rad/s^2]
  };
  long newest_tick_ = -1;
  std::deque<Bound> ahead_;  // offered, not yet of a tick before the latest solve's
  Bound held_;               // the newest of a tick before the latest solve's
  bool has_held_ = false;
};

}  // namespace gustguard::scheme
