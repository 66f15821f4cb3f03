// The worker's side of latency compensation (docs/latency.md): the delay of its plans as the
// command stream shows it, and the state predicted that far ahead.
#include <gtest/gtest.h>

#include "gustguard/model/params.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/scheme/latency_compensator.hpp"
#include "scenarios.hpp"

using namespace gustguard;

TEST(LatencyCompensator, LeadIsTheNinetiethPercentileOfTheFirstUseDelays) {
  scheme::LatencyCompensator c(test::paper_scenario(), 10);
  EXPECT_EQ(c.lead_ticks(), 0);  // nothing observed yet
  for (long k = 0; k < 10; ++k) {
    c.published(k, k);                // solved from tick k, applies from k
    c.used(k, k + (k == 4 ? 5 : 2));  // first used two ticks later, once five
    c.used(k, k + 3);                 // later uses are not observations
  }
  EXPECT_EQ(c.observations(), 10u);
  EXPECT_EQ(c.lead_ticks(), 2);  // one stall in ten does not set the lead
  c.used(99, 100);               // a plan it never published
  EXPECT_EQ(c.observations(), 10u);
  // The window moves: three late plans of the last ten set it.
  for (long k = 10; k < 13; ++k) {
    c.published(k, k);
    c.used(k, k + 4);
  }
  EXPECT_EQ(c.lead_ticks(), 4);
}

// One worker's plans apply from strictly later ticks, all within the run: a lead that falls
// (the delay shrank) is held up to the tick after the last plan, one past the end is cut to it,
// and once the last tick has its plan a solve has no tick left.
TEST(LatencyCompensator, LeadKeepsPlanTicksIncreasingAndInsideTheRun) {
  scheme::LatencyCompensator c(test::paper_scenario(), 4);
  EXPECT_EQ(c.lead_for(0, 400), 0);  // no delay seen, nothing published
  // The delay falls to zero just after a plan solved three ticks ahead went out.
  for (long k = 10; k < 14; ++k) {
    c.published(k, k);
    c.used(k, k);
  }
  c.published(14, 17);
  EXPECT_EQ(c.lead_ticks(), 0);
  EXPECT_EQ(c.lead_for(15, 400), 3);  // tick 18, not 15: ticks 15..17 have their plan
  EXPECT_EQ(c.lead_for(18, 400), 0);
  // The end of the run, at a delay of three ticks.
  for (long k = 20; k < 24; ++k) {
    c.published(k, k + 3);
    c.used(k + 3, k + 3);
  }
  EXPECT_EQ(c.lead_ticks(), 3);
  EXPECT_EQ(c.lead_for(398, 400), 2);  // not 3: tick 401 is past the run
  c.published(398, 400);
  EXPECT_EQ(c.lead_for(399, 400), -1);  // tick 400 has its plan: no tick left
  EXPECT_EQ(c.lead_for(400, 400), -1);
}

TEST(LatencyCompensator, PredictsTheNominalModelUnderThePreviousPlan) {
  const scenario::Scenario s = test::paper_scenario();
  scheme::LatencyCompensator c(s);
  model::State x = model::State::Zero();
  x[model::kAlpha] = 0.05;
  EXPECT_EQ(c.predict(x, 7, 0, nullptr), x);
  nmpc::Plan prev;
  prev.tick = 6;
  prev.horizon = 15;
  prev.u[1] = 0.1;  // what indi applies at tick 7
  prev.u[2] = -0.1;
  const model::WingModel m(s.params);
  model::State y = x;
  for (double u : {0.1, -0.1}) {
    for (int i = 0; i < 10; ++i)
      y = model::rk4_step(m, y, u, 0.0, 1e-3, model::Gust{0.0, 1.0, 0.0});
  }
  EXPECT_EQ(c.predict(x, 7, 2, &prev), y);
}
