// The NMPC stage as the runner and the service drive it: the scenario's period, the plan's
// bookkeeping, a failure as a status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "gustguard/nmpc/from_scenario.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"
#include "scenarios.hpp"

namespace gustguard::scheme {
namespace {

using test::shipped_scenario;

TEST(NmpcStage, SolvesOnItsPeriodAndStampsThePlan) {
  const scenario::Scenario s = shipped_scenario("nmpc_6p67hz_g4.yaml");
  ASSERT_EQ(s.controller.nmpc_period_ticks, 15);
  auto stage = make_nmpc_stage(s);
  EXPECT_TRUE(stage->solves_at(0));
  EXPECT_FALSE(stage->solves_at(1));
  EXPECT_FALSE(stage->solves_at(14));
  EXPECT_TRUE(stage->solves_at(15));
  EXPECT_TRUE(stage->solves_at(30));
  model::State x = model::State::Zero();
  x[model::kAlpha] = model::deg2rad(10.0);
  const nmpc::Plan& p = stage->solve({15, 150, 0.15}, x, 0.0);
  EXPECT_TRUE(p.usable()) << nmpc::to_string(p.status);
  EXPECT_EQ(p.tick, 15);
  EXPECT_EQ(p.seq, 150);
  EXPECT_DOUBLE_EQ(p.t, 0.15);
  EXPECT_EQ(p.horizon, s.controller.nmpc.horizon_steps);
  EXPECT_EQ(p.x[0][model::kAlpha], x[model::kAlpha]);
  EXPECT_GT(p.iterations, 0);
  EXPECT_GT(p.solve_ms, 0.0);
}

TEST(NmpcStage, ReportsANonFiniteStateAsAFailedPlan) {
  auto stage = make_nmpc_stage(shipped_scenario("robust_nmpc_g4.yaml"));
  model::State x = model::State::Zero();
  x[model::kAlphadot] = INFINITY;
  EXPECT_EQ(stage->solve({0, 0, 0.0}, x, 1200.0).status, nmpc::SolveStatus::kFailed);
  const nmpc::Plan& p = stage->solve({1, 10, 0.01}, model::State::Zero(), 1200.0);
  EXPECT_TRUE(p.usable());
  EXPECT_NEAR(p.alpha_hi[1], model::deg2rad(5.0), 1e-12);  // wbar 1200: the margin at step 2
}

// controller.formulation selects the NLP; single shooting by default; other values are refused.
TEST(NmpcStage, ScenarioSelectsTheFormulation) {
  const scenario::Scenario d = shipped_scenario("nmpc_100hz_g4.yaml");
  EXPECT_EQ(nmpc::solver_options(d.controller).ocp.formulation, nmpc::Formulation::kSingleShooting);
  const std::string path = ::testing::TempDir() + "gustguard_formulation.yaml";
  auto with = [&](const std::string& value) {
    std::ofstream f(path);
    f << "duration_s: 1.0\nparameters: paper\ncontroller:\n  scheme: nmpc\n  formulation: " << value
      << "\n";
  };
  with("multiple_shooting");
  const scenario::Scenario m = scenario::load_scenario(path);
  EXPECT_EQ(nmpc::solver_options(m.controller).ocp.formulation,
            nmpc::Formulation::kMultipleShooting);
  EXPECT_TRUE(make_nmpc_stage(m)->solve({0, 0, 0.0}, model::State::Zero(), 0.0).usable());
  with("direct_collocation");
  EXPECT_ANY_THROW(scenario::load_scenario(path));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace gustguard::scheme
