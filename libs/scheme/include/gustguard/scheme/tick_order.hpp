#pragma once
// The order of one control tick (docs/architecture.md, "One control tick"), as rules every
// participant of a tick asks: the in-process StagedScheme, which calls the stages in this order,
// and each service, which waits in lockstep for exactly the inputs of the tick.
//
// Tick k starts at plant sample seq = 10 k. In lockstep:
//   1. the plant publishes samples 10k-9 .. 10k;
//   2. on its ticks the worker solves from state 10k with bound k-1 (online; bound -1 is the
//      configured initial value), publishes plan k;
//   3. indi, having filtered every sample up to 10k, waits for plan k on the worker's ticks and
//      publishes command k and residue k;
//   4. the bound monitor folds residue k in, publishes bound k;
//   5. the plant waits for command k and integrates samples 10k+1 .. 10k+10.
// In realtime nobody waits: each takes the newest input it has (and says how old it is).
#include <cmath>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scheme {

enum class Clock { kLockstep = 0, kRealtime = 1 };

class TickOrder {
 public:
  explicit TickOrder(const scenario::Scenario& s)
      : samples_per_tick_(std::lround(s.controller.control_period_s / s.dt_s)),
        plan_period_(s.controller.nmpc_period_ticks < 1 ? 1 : s.controller.nmpc_period_ticks),
        online_(s.controller.wbar_online),
        closed_loop_(s.closed_loop()),
        last_seq_(s.samples()) {}

  long samples_per_tick() const { return samples_per_tick_; }
  int plan_period_ticks() const { return plan_period_; }
  bool closed_loop() const { return closed_loop_; }
  long last_seq() const { return last_seq_; }
  // The run has ticks 0 .. last_tick(): the final sample is a tick as well.
  long last_tick() const { return last_seq_ / samples_per_tick_; }

  bool is_tick_sample(long seq) const { return seq >= 0 && seq % samples_per_tick_ == 0; }
  long tick_of(long seq) const { return seq / samples_per_tick_; }
  long seq_of(long tick) const { return tick * samples_per_tick_; }
  // A run stopped after sample `seq` (an until_stopped run on SIGINT/SIGTERM) ends at the next
  // tick sample: the tick under way is finished and, as at a planned end, the last sample is a
  // tick's.
  long end_after(long seq) const {
    const long e = seq_of(tick_of(seq) + 1);
    return e < last_seq_ ? e : last_seq_;
  }
  // The worker solves on these ticks (k % nmpc_period_ticks == 0).
  bool worker_solves_at(long k) const { return k >= 0 && k % plan_period_ == 0; }
  // The age the lockstep order gives the plan at tick k: the ticks since the worker's last tick.
  long scheduled_plan_age(long k) const { return k % plan_period_; }

  // Step 2, lockstep: the worker may solve tick k once it has the bound of tick k-1 (online;
  // none before tick 1) -- `newest_bound_tick` is the newest bound it has received, -1 none.
  bool worker_may_solve(long k, long newest_bound_tick) const {
    return !online_ || k < 1 || newest_bound_tick >= k - 1;
  }
  // Step 3, lockstep: indi may command tick k once plan k has come on the worker's ticks.
  bool indi_may_command(long k, long newest_plan_tick) const {
    return !worker_solves_at(k) || newest_plan_tick >= k;
  }
  // Step 5, lockstep: the plant may integrate past sample 10k once command k has come.
  bool plant_may_integrate(long k, long newest_command_tick) const {
    return !closed_loop_ || newest_command_tick >= k;
  }

  // Realtime catch-up: a consumer behind the wall clock acts on the newest tick only. indi, with
  // tick `pending` due and a sample of a later tick already queued, skips `pending`'s command.
  bool superseded(long pending_tick, long newest_queued_seq) const {
    return tick_of(newest_queued_seq) > pending_tick;
  }

 private:
  long samples_per_tick_;
  int plan_period_;
  bool online_;
  bool closed_loop_;
  long last_seq_;
};

}  // namespace gustguard::scheme
