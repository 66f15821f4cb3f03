// The indi stage's choice of law: the plan at its age, compensation off for the NMPC-only
// schemes, and the fallback when there is no usable plan.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gustguard/model/params.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"
#include "plans.hpp"
#include "scenarios.hpp"

using namespace gustguard;
using model::deg2rad;

namespace {

// A plan whose step j asks u*_j = 0.01 (j + 1) and predicts beta x*_{j+1} = 0.02 (j + 1).
nmpc::Plan ramp_plan() {
  nmpc::Plan p = test::zero_plan();
  p.tick = 0;
  for (int j = 0; j < 15; ++j) {
    p.u[static_cast<size_t>(j)] = 0.01 * (j + 1);
    p.x[static_cast<size_t>(j + 1)][model::kBeta] = 0.02 * (j + 1);
  }
  return p;
}

// Feeds the wing at rest for `n` samples.
void rest(scheme::IndiStage& st, long n) {
  for (long i = 0; i <= n; ++i) st.on_sample(i, i * 1e-3, model::State::Zero());
}

}  // namespace

TEST(IndiStage, UsesThePlanAtItsAge) {
  auto st = scheme::make_indi_stage(test::paper_scenario("indi_robust_nmpc"));
  rest(*st, 100);
  const nmpc::Plan p = ramp_plan();
  scheme::ResidueSample r;
  const scheme::CommandSample c = st->command({13, 130}, &p, 3, &r);
  EXPECT_FALSE(c.fallback);
  EXPECT_EQ(c.plan_age, 3);
  EXPECT_DOUBLE_EQ(c.u0, 0.04);
  EXPECT_DOUBLE_EQ(c.beta_ref, 0.08);
  // Wing at rest, no disturbance: w = 0, so beta_d = beta_ref, and the residue is g beta_ref.
  EXPECT_NEAR(r.w_alpha, 0.0, 1e-12);
  EXPECT_NEAR(c.beta_d, 0.08, 1e-12);
  const double g_alpha = model::WingModel(test::paper_params()).g_accel()[1];
  EXPECT_NEAR(r.w_res_alpha, g_alpha * (0.0 - 0.08), 1e-12);
  EXPECT_TRUE(r.valid);
  // The bounded law with beta_f = 0: X = 5 beta_d - u0.
  const double X = 5.0 * 0.08 - 0.04, du = deg2rad(10.0) - 0.04;
  EXPECT_NEAR(c.beta_c, 0.04 + du * std::tanh(X / du), 1e-12);
}

TEST(IndiStage, WithCompensationOffCommandsThePlan) {
  for (const char* scheme : {"nmpc", "robust_nmpc"}) {
    auto st = scheme::make_indi_stage(test::paper_scenario(scheme));
    rest(*st, 100);
    nmpc::Plan p = ramp_plan();
    scheme::ResidueSample r;
    scheme::CommandSample c = st->command({10, 100}, &p, 2, &r);
    EXPECT_DOUBLE_EQ(c.beta_c, 0.03) << scheme;
    EXPECT_DOUBLE_EQ(c.beta_d, c.beta_ref) << scheme;
    EXPECT_FALSE(c.fallback);
    EXPECT_TRUE(r.valid);  // reported in every scheme
    p.u[14] = 1.0;         // beyond the limit: clamped, and flagged saturated
    c = st->command({11, 110}, &p, 14, &r);
    EXPECT_DOUBLE_EQ(c.beta_c, deg2rad(10.0));
    EXPECT_TRUE(c.saturated);
    p.u[14] = std::numeric_limits<double>::quiet_NaN();
    c = st->command({12, 120}, &p, 14, &r);
    EXPECT_EQ(c.beta_c, 0.0);
    EXPECT_TRUE(c.nonfinite);
  }
}

TEST(IndiStage, FallsBackToAZeroPlanWithoutAUsableOne) {
  const scenario::Scenario s = test::paper_scenario("indi_robust_nmpc");
  auto st = scheme::make_indi_stage(s);
  rest(*st, 100);
  nmpc::Plan p = ramp_plan();
  scheme::ResidueSample r;
  // No plan yet.
  scheme::CommandSample c = st->command({10, 100}, nullptr, 0, &r);
  EXPECT_TRUE(c.fallback);
  EXPECT_EQ(c.u0, 0.0);
  EXPECT_EQ(c.beta_ref, 0.0);
  EXPECT_NEAR(c.beta_c, 0.0, 1e-12);  // INDI alone, nothing to reject
  // Too old: 16 ticks = 160 ms > plan_max_age_ms = 150 ms; 15 ticks is still used.
  EXPECT_FALSE(st->command({10, 100}, &p, 15, &r).fallback);
  EXPECT_TRUE(st->command({10, 100}, &p, 16, &r).fallback);
  // A failed solve.
  p.status = nmpc::SolveStatus::kFailed;
  EXPECT_TRUE(st->command({10, 100}, &p, 0, &r).fallback);
  p.status = nmpc::SolveStatus::kAcceptable;
  EXPECT_FALSE(st->command({10, 100}, &p, 0, &r).fallback);
}

TEST(IndiStage, SurvivesANonfiniteMeasurement) {
  auto st = scheme::make_indi_stage(test::paper_scenario("indi_robust_nmpc"));
  rest(*st, 100);
  model::State bad = model::State::Zero();
  bad[model::kAlphadot] = std::numeric_limits<double>::infinity();
  st->on_sample(101, 0.101, bad);
  const nmpc::Plan p = ramp_plan();
  scheme::ResidueSample r;
  const scheme::CommandSample c = st->command({11, 110}, &p, 0, &r);
  EXPECT_TRUE(std::isfinite(c.beta_c));
  EXPECT_FALSE(c.nonfinite);  // the filter held the last good sample: nothing non-finite left
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.w_alpha, 0.0, 1e-12);
}
