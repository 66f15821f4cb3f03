// The rules of a control tick (libs/scheme): the lockstep order, which plan drives a tick and how
// old it is (with a standby source), the bound a solve uses, and the plant's stale-command rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gustguard/model/params.hpp"
#include "gustguard/scheme/bound_choice.hpp"
#include "gustguard/scheme/command_hold.hpp"
#include "gustguard/scheme/estimate_choice.hpp"
#include "gustguard/scheme/plan_holder.hpp"
#include "gustguard/scheme/report_wait.hpp"
#include "gustguard/scheme/tick_order.hpp"
#include "gustguard/scheme/tick_record.hpp"
#include "plans.hpp"
#include "scenarios.hpp"

using namespace gustguard;
using scheme::PlanHolder;
using scheme::PlanOffer;

namespace {

scenario::Scenario make(const char* scheme, int period = 1, bool online = false) {
  scenario::Scenario s = test::paper_scenario(scheme);
  s.controller.nmpc_period_ticks = period;
  s.controller.wbar_online = online;
  s.controller.wbar = online ? 0.0 : 1200.0;
  s.bound.initial_wbar = 220.0;
  s.duration_s = 1.0;
  return s;
}

nmpc::Plan plan(long tick, nmpc::SolveStatus st = nmpc::SolveStatus::kSuccess) {
  nmpc::Plan p = test::zero_plan();
  p.tick = tick;
  p.seq = 10 * tick;
  p.status = st;
  for (int j = 0; j < 15; ++j) p.u[static_cast<size_t>(j)] = 0.01 * (j + 1) + tick;
  return p;
}

}  // namespace

TEST(TickOrder, LockstepWaitsForExactlyTheInputsOfTheTick) {
  const scheme::TickOrder o(make("indi_robust_nmpc", 15, true));
  EXPECT_EQ(o.samples_per_tick(), 10);
  EXPECT_EQ(o.last_seq(), 1000);
  EXPECT_EQ(o.last_tick(), 100);
  EXPECT_TRUE(o.is_tick_sample(30));
  EXPECT_FALSE(o.is_tick_sample(31));
  EXPECT_FALSE(o.is_tick_sample(-10));
  EXPECT_TRUE(o.worker_solves_at(0));
  EXPECT_FALSE(o.worker_solves_at(14));
  EXPECT_TRUE(o.worker_solves_at(15));
  EXPECT_EQ(o.scheduled_plan_age(17), 2);
  // The worker: bound k-1 (online), none needed before tick 1.
  EXPECT_TRUE(o.worker_may_solve(0, -1));
  EXPECT_FALSE(o.worker_may_solve(15, 13));
  EXPECT_TRUE(o.worker_may_solve(15, 14));
  // indi: plan k on the worker's ticks only.
  EXPECT_FALSE(o.indi_may_command(15, 0));
  EXPECT_TRUE(o.indi_may_command(15, 15));
  EXPECT_TRUE(o.indi_may_command(16, 15));
  // The plant: command k.
  EXPECT_FALSE(o.plant_may_integrate(16, 15));
  EXPECT_TRUE(o.plant_may_integrate(16, 16));
  // Realtime catch-up: a later tick's sample already queued.
  EXPECT_TRUE(o.superseded(3, 40));
  EXPECT_FALSE(o.superseded(3, 39));
  // Offline bound, open loop: nothing to wait for.
  const scheme::TickOrder off(make("robust_nmpc"));
  EXPECT_TRUE(off.worker_may_solve(7, -1));
  const scheme::TickOrder open(make("open_loop"));
  EXPECT_TRUE(open.plant_may_integrate(7, -1));
}

TEST(PlanHolder, KeepsTheNewestUsablePlanAndAgesIt) {
  PlanHolder h({1, 1});
  EXPECT_EQ(h.use(0).plan, nullptr);
  EXPECT_EQ(h.offer(plan(0), 0), PlanOffer::kAccepted);
  EXPECT_EQ(h.offer(plan(0), 0), PlanOffer::kRepeat);
  EXPECT_EQ(h.offer(plan(1, nmpc::SolveStatus::kMaxIterations), 0), PlanOffer::kUnusable);
  EXPECT_EQ(h.owner_newest_tick(), 1);  // seen: the worker is alive
  scheme::PlanUse u = h.use(1);
  ASSERT_NE(u.plan, nullptr);
  EXPECT_EQ(u.plan->tick, 0);  // the failed solve is stale: the last usable plan goes on
  EXPECT_EQ(u.age, 1);
  EXPECT_TRUE(u.shifted);
  EXPECT_EQ(h.offer(plan(3), 0), PlanOffer::kAccepted);
  EXPECT_EQ(h.offer(plan(2), 0), PlanOffer::kRepeat);  // out of order
  u = h.use(3);
  EXPECT_EQ(u.plan->tick, 3);
  EXPECT_EQ(u.age, 0);
  EXPECT_FALSE(u.shifted);
  // Realtime, indi behind the worker: a plan from a later state is used as fresh.
  u = h.use(2);
  EXPECT_TRUE(u.behind);
  EXPECT_EQ(u.age, 0);
  EXPECT_EQ(h.offer(plan(4), 7), PlanOffer::kUnknownSource);
  EXPECT_EQ(h.unusable(), 1u);
}

TEST(PlanHolder, AgesWithinTheScheduleOfASlowWorkerAreNotShifted) {
  PlanHolder h({1, 15});
  h.offer(plan(15), 0);
  EXPECT_FALSE(h.use(29).shifted);
  EXPECT_TRUE(h.use(30).shifted);
}

TEST(PlanHolder, AnAbsurdTickCannotWrapTheAge) {
  PlanHolder h({1, 1});
  EXPECT_EQ(h.offer(plan(-5), 0), PlanOffer::kRepeat);  // before any tick of the run
  h.offer(plan(0), 0);
  const scheme::PlanUse u = h.use(900000000000000L);
  EXPECT_EQ(u.age, std::numeric_limits<int>::max());
}

TEST(PlanHolder, StandbyTakesOverWhenTheOwnerIsLostAndKeepsTheStream) {
  PlanHolder h({2, 1});
  for (long k = 0; k <= 5; ++k) {
    h.offer(plan(k), 0);
    h.offer(plan(k), 1);
    EXPECT_EQ(h.use(k).source, 0);
  }
  h.offer(plan(6), 1);  // the primary died before plan 6
  h.set_alive(0, false);
  EXPECT_EQ(h.owner(), 1);
  const scheme::PlanUse u = h.use(6);
  EXPECT_EQ(u.source, 1);
  EXPECT_EQ(u.plan->tick, 6);  // no gap
  EXPECT_EQ(h.takeovers(), 1u);
  // The primary restarts (cold) and delivers again: it does not take the stream back.
  h.set_alive(0, true);
  for (long k = 7; k <= 12; ++k) {
    h.offer(plan(k), 0);
    h.offer(plan(k), 1);
    EXPECT_EQ(h.use(k).source, 1);
  }
  EXPECT_EQ(h.takeovers(), 1u);
}

TEST(PlanHolder, AnOwnerThatFallsBehindLosesTheStreamAfterTheLag) {
  PlanHolder h({2, 1});
  h.offer(plan(0), 0);
  h.offer(plan(0), 1);
  // Realtime: the primary stops delivering, the standby goes on; two workers at the same phase
  // trade places by one tick on arrival order, so one tick behind is not yet a takeover.
  h.offer(plan(1), 1);
  EXPECT_EQ(h.use(2).source, 0);
  h.offer(plan(2), 1);
  const scheme::PlanUse u = h.use(3);
  EXPECT_EQ(u.source, 1);
  EXPECT_EQ(u.plan->tick, 2);
  EXPECT_EQ(h.takeovers(), 1u);
}

TEST(BoundChoice, OfflineValueOrTheNewestOnlineBound) {
  scheme::BoundChoice off(make("robust_nmpc"));
  EXPECT_DOUBLE_EQ(off.for_solve(0), 1200.0);
  EXPECT_DOUBLE_EQ(off.for_solve(50), 1200.0);
  scheme::BoundChoice on(make("indi_robust_nmpc", 1, true));
  EXPECT_DOUBLE_EQ(on.for_solve(0), 220.0);  // bound "-1"
  EXPECT_DOUBLE_EQ(on.for_solve(5), 220.0);  // none has come yet
  EXPECT_TRUE(on.offer(0, 300.0));
  EXPECT_DOUBLE_EQ(on.for_solve(0), 220.0);  // tick 0 always uses bound "-1"
  EXPECT_DOUBLE_EQ(on.for_solve(1), 300.0);
  EXPECT_TRUE(on.offer(1, 350.0));
  EXPECT_FALSE(on.offer(1, 999.0));  // repeated
  EXPECT_FALSE(on.offer(0, 999.0));  // older
  EXPECT_DOUBLE_EQ(on.for_solve(2), 350.0);
  EXPECT_EQ(on.newest_tick(), 1);
}

// A standby that lags the worker indi follows has bounds k and k+1 before it solves tick k: its
// solve of tick k still takes bound k-1, as the other worker's did (and the in-process run's).
TEST(BoundChoice, ASolveTakesTheBoundOfTheTickBeforeItsOwnEvenWithNewerOnesHeld) {
  scheme::BoundChoice c(make("indi_robust_nmpc", 1, true));
  EXPECT_TRUE(c.offer(0, 300.0));
  EXPECT_TRUE(c.offer(1, 350.0));
  EXPECT_TRUE(c.offer(2, 400.0));
  EXPECT_EQ(c.newest_tick(), 2);
  EXPECT_DOUBLE_EQ(c.for_solve(1), 300.0);
  EXPECT_DOUBLE_EQ(c.for_solve(2), 350.0);
  EXPECT_DOUBLE_EQ(c.for_solve(2), 350.0);  // asked again
  EXPECT_DOUBLE_EQ(c.for_solve(3), 400.0);
  EXPECT_DOUBLE_EQ(c.for_solve(9), 400.0);  // nothing newer: the newest before 9
}

// The disturbance-aware worker's estimate: lockstep waits for the tick's own; a solve never uses
// a later tick's, and falls back to the newest earlier one, or to none (a zero estimate).
TEST(EstimateChoice, TheTicksOwnOrTheNewestEarlierNeverALaterOne) {
  scheme::EstimateChoice c;
  EXPECT_FALSE(c.ready(0));
  EXPECT_FALSE(c.for_solve(5).valid);
  auto est = [](long tick, double w) {
    scheme::EstimateSample e;
    e.tick = tick;
    e.seq = 10 * tick;
    e.w_alpha = w;
    e.valid = true;
    return e;
  };
  EXPECT_TRUE(c.offer(est(3, 30.0)));
  EXPECT_FALSE(c.offer(est(3, 31.0)));  // repeated
  EXPECT_FALSE(c.offer(est(2, 20.0)));  // older
  EXPECT_TRUE(c.ready(3));
  EXPECT_FALSE(c.ready(4));
  EXPECT_EQ(c.for_solve(3).w_alpha, 30.0);
  EXPECT_EQ(c.for_solve(4).w_alpha, 30.0);  // realtime: tick 4's is on its way
  EXPECT_FALSE(c.for_solve(2).valid);       // nothing of tick 2 or before is held
  for (long k = 4; k < 20; ++k) c.offer(est(k, 10.0 * k));
  EXPECT_EQ(c.for_solve(19).w_alpha, 190.0);
  EXPECT_EQ(c.for_solve(15).w_alpha, 150.0);  // the newest few are held
  EXPECT_EQ(c.newest_tick(), 19);
}

TEST(CommandHold, LockstepAppliesTheCommandOfTheTick) {
  scheme::CommandHold open(make("open_loop"));
  EXPECT_EQ(open.lockstep().source, scheme::CommandHold::Source::kNone);
  scheme::CommandHold h(make("indi_robust_nmpc"));
  EXPECT_TRUE(h.offer(0, 0.05, 0));
  EXPECT_FALSE(h.offer(0, 0.07, 0));  // repeated
  EXPECT_TRUE(h.offer(2, 0.06, 0));
  EXPECT_FALSE(h.offer(1, 0.07, 0));  // out of order
  EXPECT_EQ(h.newest_tick(), 2);
  const auto a = h.lockstep();
  EXPECT_DOUBLE_EQ(a.beta_c, 0.06);
  EXPECT_EQ(a.source, scheme::CommandHold::Source::kFresh);
}

TEST(CommandHold, RealtimeHoldsAStaleCommandThenZeroesItAndCounts) {
  scenario::Scenario s = make("indi_robust_nmpc");
  s.realtime.command_hold_ms = 30.0;
  scheme::CommandHold h(s);
  const std::uint64_t start = 1'000'000'000, ms = 1'000'000;
  // Before the first command the hold counts from the start of the run.
  EXPECT_EQ(h.realtime(start + 5 * ms, start).source, scheme::CommandHold::Source::kNone);
  EXPECT_EQ(h.realtime(start + 40 * ms, start).source, scheme::CommandHold::Source::kZeroed);
  h.offer(0, 0.1, start + 50 * ms);
  auto a = h.realtime(start + 60 * ms, start);  // 10 ms: fresh (<= 15 ms)
  EXPECT_EQ(a.source, scheme::CommandHold::Source::kFresh);
  EXPECT_DOUBLE_EQ(a.beta_c, 0.1);
  EXPECT_NEAR(a.age_ms, 10.0, 1e-9);
  a = h.realtime(start + 70 * ms, start);  // 20 ms: held
  EXPECT_EQ(a.source, scheme::CommandHold::Source::kHeld);
  EXPECT_DOUBLE_EQ(a.beta_c, 0.1);
  a = h.realtime(start + 81 * ms, start);  // 31 ms: zeroed
  EXPECT_EQ(a.source, scheme::CommandHold::Source::kZeroed);
  EXPECT_EQ(a.beta_c, 0.0);
  EXPECT_EQ(h.held(), 1u);
  EXPECT_EQ(h.zeroed(), 2u);
}

TEST(CommandHold, AppliesOnlyWhatTheActuatorCanTake) {
  const double max = test::paper_params().beta_max;
  EXPECT_EQ(scheme::CommandHold::limited(std::numeric_limits<double>::quiet_NaN(), max), 0.0);
  EXPECT_EQ(scheme::CommandHold::limited(1.0, max), max);
  EXPECT_EQ(scheme::CommandHold::limited(-1.0, max), -max);
  scheme::CommandHold h(make("indi_robust_nmpc"));
  h.offer(0, 5.0, 0);
  EXPECT_EQ(h.lockstep().beta_c, max);  // the truth records the command applied
}

TEST(TickRecord, ColumnsAndValuesOfATick) {
  nmpc::Plan p = plan(4);
  p.wbar = 220.0;
  for (int i = 0; i <= 15; ++i) p.x[static_cast<size_t>(i)][model::kAlpha] = 0.001 * i;
  for (int i = 0; i < 15; ++i) {
    p.alpha_lo[static_cast<size_t>(i)] = -0.1 - i;
    p.alpha_hi[static_cast<size_t>(i)] = 0.1 + i;
    p.slack[static_cast<size_t>(i)] = i == 9 ? 0.02 : 0.0;
  }
  scheme::TickRecord r;
  scheme::record_plan_in_use(p, 2, 2, &r);
  EXPECT_EQ(r.plan_tick, 4);
  EXPECT_DOUBLE_EQ(r.alpha_pred_1, 0.003);  // x*_{j+1}
  EXPECT_DOUBLE_EQ(r.alpha_hi_1, 2.1);
  EXPECT_DOUBLE_EQ(r.max_slack, 0.02);
  scheme::record_plan_in_use(p, 40, 40, &r);  // beyond the horizon: the last step
  EXPECT_DOUBLE_EQ(r.alpha_pred_1, 0.015);
  EXPECT_DOUBLE_EQ(r.alpha_lo_1, -14.1);
  std::vector<double> v;
  scheme::tick_values(r, &v);
  EXPECT_EQ(v.size(), scheme::tick_columns().size());
  EXPECT_EQ(v[11], 40.0);  // plan_age
  EXPECT_EQ(v[12], static_cast<double>(nmpc::SolveStatus::kNotSolved));
}

TEST(PlanHolder, APlanAppliesFromItsTickAndTheOneBeforeGoesOnUntilThen) {
  PlanHolder h({1, 1});
  h.offer(plan(10), 0);
  EXPECT_EQ(h.use(10).plan->tick, 10);
  // Solved from the state of tick 11 predicted two ticks ahead: it applies from tick 13.
  EXPECT_EQ(h.offer(plan(13), 0), PlanOffer::kAccepted);
  scheme::PlanUse u = h.use(12);
  EXPECT_EQ(u.plan->tick, 10);
  EXPECT_EQ(u.step, 2);
  u = h.use(13);
  EXPECT_EQ(u.plan->tick, 13);
  EXPECT_EQ(u.step, 0);
}

// A worker that solves two ticks ahead delivers plan k+2 at tick k, before plan k+1 is due:
// every plan still comes into force on its own tick (a single waiting slot handed each plan on
// to the next and applied none, so the plan in force aged into the fallback).
TEST(PlanHolder, PlansTwoTicksAheadEachComeIntoForceOnTheirTick) {
  PlanHolder h({1, 1});
  h.offer(plan(0), 0);
  for (long k = 0; k < 40; ++k) {
    EXPECT_EQ(h.offer(plan(k + 2), 0), PlanOffer::kAccepted);
    const scheme::PlanUse u = h.use(k);
    ASSERT_NE(u.plan, nullptr);
    if (k == 1) continue;  // plan 1 never came (it would have at tick -1): plan 0 goes on
    EXPECT_EQ(u.plan->tick, k) << k;
    EXPECT_EQ(u.age, 0) << k;
  }
  // A lead beyond what waits (kMaxPending ticks): the oldest comes into force early, the plan
  // in force is never older than before.
  PlanHolder far({1, 1});
  far.offer(plan(0), 0);
  for (long t = 1; t <= 20; ++t) far.offer(plan(t), 0);
  EXPECT_GE(far.use(0).plan->tick, 0);
  EXPECT_EQ(far.use(20).plan->tick, 20);
}

TEST(PlanHolder, WithoutLatencyCompensationTheStepIsTheScheduledOne) {
  PlanHolder fast({1, 1, 0, false});
  fast.offer(plan(10), 0);
  scheme::PlanUse u = fast.use(12);  // two ticks late
  EXPECT_EQ(u.age, 2);
  EXPECT_EQ(u.step, 0);  // applied as if it had come at once
  PlanHolder slow({1, 15, 0, false});
  slow.offer(plan(15), 0);
  EXPECT_EQ(slow.use(20).step, 5);  // the schedule: k mod 15
  EXPECT_EQ(slow.use(31).step, 1);  // the next plan is late: the schedule's step, not the age
  EXPECT_EQ(slow.use(31).age, 16);
}

TEST(PlanHolder, LockstepGivesUpAStalledOwnerWhenTheStandbyHasThePlan) {
  PlanHolder h({2, 1});
  h.offer(plan(0), 0);
  h.offer(plan(0), 1);
  EXPECT_TRUE(h.lockstep_ready(0, 10.0));
  h.offer(plan(1), 1);  // the primary is gone before plan 1; the standby delivered it
  EXPECT_FALSE(h.lockstep_ready(1, 11.0));
  EXPECT_FALSE(h.lockstep_ready(1, 11.4));  // within the patience (0.5 s)
  EXPECT_EQ(h.owner(), 0);
  EXPECT_TRUE(h.lockstep_ready(1, 11.6));
  EXPECT_EQ(h.owner(), 1);
  EXPECT_FALSE(h.alive(0));
  EXPECT_EQ(h.sources_lost(), 1u);
  EXPECT_EQ(h.use(1).plan->tick, 1);
  // The standby now drives: its plan 2 is waited for, not the primary's.
  EXPECT_FALSE(h.lockstep_ready(2, 11.7));
  h.offer(plan(2), 1);
  EXPECT_TRUE(h.lockstep_ready(2, 11.7));
}

TEST(PlanHolder, LockstepWithoutAWorkerGoesOnAfterTheLongerPatienceUntilOneDelivers) {
  PlanHolder h({1, 1});
  h.offer(plan(0), 0);
  EXPECT_TRUE(h.lockstep_ready(0, 0.0));
  EXPECT_FALSE(h.lockstep_ready(1, 1.0));
  EXPECT_FALSE(h.lockstep_ready(1, 2.9));  // nobody else has it: the longer patience (2 s)
  EXPECT_TRUE(h.lockstep_ready(1, 3.1));
  EXPECT_TRUE(h.lockstep_ready(2, 3.2));  // given up: no more waiting
  const scheme::PlanUse u = h.use(2);
  EXPECT_EQ(u.plan->tick, 0);  // the last plan ages (then the degraded mode takes it from there)
  EXPECT_EQ(u.age, 2);
  h.offer(plan(3), 0);  // a restarted worker delivers: waited for again
  EXPECT_TRUE(h.alive(0));
  EXPECT_FALSE(h.lockstep_ready(4, 4.0));
}

TEST(ReportWait, WaitsForAMatchedSensorWithinItsPatienceThenTakesItAsLost) {
  using V = scheme::ReportWait::Verdict;
  scheme::ReportWait w(1.0);
  EXPECT_EQ(w.check(false, true, 10.0), V::kSolve);  // nothing missing
  EXPECT_EQ(w.check(true, false, 10.0), V::kSolve);  // missing, but no sensor is matched
  EXPECT_FALSE(w.waiting());
  EXPECT_EQ(w.check(true, true, 10.0), V::kWait);  // the wait starts
  EXPECT_TRUE(w.waiting());
  EXPECT_EQ(w.check(true, true, 10.99), V::kWait);
  EXPECT_EQ(w.check(true, true, 11.0), V::kLost);  // the patience is spent
  EXPECT_TRUE(w.lost());
  EXPECT_FALSE(w.waiting());
  EXPECT_EQ(w.check(true, true, 11.5), V::kSolve);  // a lost sensor is not waited for
  EXPECT_TRUE(w.on_report());                       // it reports again
  EXPECT_FALSE(w.lost());
  EXPECT_FALSE(w.on_report());
  EXPECT_EQ(w.check(true, true, 20.0), V::kWait);  // and is waited for again, from now
  EXPECT_EQ(w.check(true, true, 20.5), V::kWait);
}

TEST(ReportWait, AReportInTimeEndsTheWaitAndTheNextOneStartsAfresh) {
  using V = scheme::ReportWait::Verdict;
  scheme::ReportWait w(1.0);
  EXPECT_EQ(w.check(true, true, 0.0), V::kWait);
  EXPECT_EQ(w.check(false, true, 0.9), V::kSolve);  // the report came
  EXPECT_EQ(w.check(true, true, 5.0), V::kWait);    // a new wait, not 5 s into the old one
  EXPECT_EQ(w.check(true, true, 5.9), V::kWait);
  EXPECT_EQ(w.check(true, true, 6.0), V::kLost);
}
