#pragma once
// The worker's side of latency compensation (docs/latency.md). A plan reaches indi some ticks
// after the state it was solved from; the worker observes how many from the command stream (the
// tick of the first command that used each of its plans: no clock synchronisation needed),
// predicts the state that many ticks ahead with the nominal model under the inputs its previous
// plan gives for those ticks, and solves from that state. The plan then carries the tick it
// applies from (state tick + lead), and indi applies it from that tick on at its age.
#include <cstddef>
#include <vector>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scheme {

class LatencyCompensator {
 public:
  explicit LatencyCompensator(const scenario::Scenario& s, std::size_t window = 50);

  // The worker published a plan solved from the state of tick `state_tick`, applying from
  // `plan_tick`.
  void published(long state_tick, long plan_tick);
  // A command of tick k used the plan of tick `plan_tick`: the first use of each plan is one
  // observation of the delay.
  void used(long plan_tick, long k);

  // [ticks] the lead to solve for: the 90 % quantile of the observed delays (0 before any),
  // at most max_lead_ticks.
  long lead_ticks() const;
  // [ticks] the lead of a solve from the state of tick k in a run whose last tick is
  // `last_tick`: lead_ticks(), raised so that the plan applies from a later tick than the last
  // one published (one worker's plans never share a tick: the log and the delay observations key
  // them by tick) and lowered so that it applies within the run. -1 when no tick is left (the
  // last plan published already applies from last_tick).
  long lead_for(long k, long last_tick) const;
  std::size_t observations() const { return delays_.size(); }

  // The state `lead` ticks after x (the state of tick k) under the inputs the plan `prev` (null:
  // zero) gives for those ticks, on the nominal model at the plant's step.
  model::State predict(const model::State& x, long k, long lead, const nmpc::Plan* prev) const;

 private:
  struct Published {
    long state_tick = -1, plan_tick = -1;
    bool used = false;
  };
  model::WingModel model_;
  model::Gust none_{0.0, 1.0, 0.0};
  double dt_;  // [s] plant step
  long steps_per_tick_;
  long max_lead_;                     // [ticks] realtime.plan_max_age_ms / control period
  std::vector<Published> published_;  // ring
  long last_plan_tick_ = -1;          // of the newest plan published
  std::size_t next_ = 0;
  std::vector<long> delays_;  // ring of observed delays [ticks]
  std::size_t next_delay_ = 0, window_;
};

}  // namespace gustguard::scheme
