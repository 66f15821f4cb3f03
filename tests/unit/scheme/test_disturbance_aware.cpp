// The disturbance-aware scheme's stages in-process: the worker solves with indi's estimate of
// the same tick, indi acts on what the plan did not foresee, and the residue is the error of the
// last period's prediction.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gustguard/model/wing_model.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "scenarios.hpp"

namespace gustguard {
namespace {

// The base scenario under the hold law, whose prediction the checks below write out: the plan
// carries the estimate unchanged, so at age 0 indi adds nothing and the residue is w - w_plan.
scenario::Scenario aware(double duration_s) {
  scenario::Scenario s = test::shipped_scenario("disturbance_aware_nmpc_g4.yaml", duration_s);
  s.controller.nmpc.disturbance_law = "hold";
  return s;
}

struct Seen {
  long ticks = 0, valid = 0, checked_residue = 0;
  double max_plan_w_error = 0.0;   // [rad/s^2] plan's w against the tick's estimate
  double max_beta_d_error = 0.0;   // [rad] beta_d against beta_ref on fresh plans
  double max_residue_error = 0.0;  // [rad/s^2] residue against the misprediction formula
  double max_residue = 0.0;        // [rad/s^2]
  double max_w = 0.0;              // [rad/s^2]
};

Seen watch(const scenario::Scenario& s) {
  scheme::StagedScheme sch(s);
  const model::WingModel m(s.params);
  const double g_alpha = m.g_accel()[1];  // [rad/s^2 per rad]
  Seen seen;
  double last_plan_w = 0.0;  // [rad/s^2] the estimate the plan of the last tick carried
  bool have_last = false;
  sch.set_tick_observer([&](const scheme::TickRecord& r, const nmpc::Plan* solved) {
    ++seen.ticks;
    if (solved == nullptr || !solved->usable()) {
      have_last = false;
      return;
    }
    const double w = r.residue.valid ? r.residue.w_alpha : 0.0;
    seen.max_plan_w_error = std::max(seen.max_plan_w_error, std::fabs(solved->w_alpha - w));
    if (r.residue.valid) ++seen.valid;
    seen.max_w = std::max(seen.max_w, std::fabs(r.residue.w_alpha));
    // The held estimate is foreseen exactly by the plan solved from it: indi adds nothing
    // (before the filter has settled the plan carries no estimate and indi rejects all of it).
    if (r.command.plan_age == 0 && r.residue.valid) {
      seen.max_beta_d_error =
          std::max(seen.max_beta_d_error, std::fabs(r.command.beta_d - r.command.beta_ref));
    }
    if (have_last) {
      const double expect =
          r.residue.w_alpha - last_plan_w + g_alpha * (r.command.beta_f - r.command.beta_ref);
      seen.max_residue_error =
          std::max(seen.max_residue_error, std::fabs(r.residue.w_res_alpha - expect));
      ++seen.checked_residue;
    }
    seen.max_residue = std::max(seen.max_residue, std::fabs(r.residue.w_res_alpha));
    last_plan_w = solved->w_alpha;
    have_last = true;
  });
  sim::run(s, &sch);
  return seen;
}

TEST(DisturbanceAware, WorkerPredictsWithTheEstimateIndiMakesAtTheSameTick) {
  const Seen seen = watch(aware(0.6));
  EXPECT_EQ(seen.ticks, 61);
  EXPECT_GT(seen.valid, 50);
  EXPECT_GT(seen.max_w, 500.0);  // the gust's estimate is there to be carried
  EXPECT_EQ(seen.max_plan_w_error, 0.0);
  EXPECT_EQ(seen.max_beta_d_error, 0.0);
}

TEST(DisturbanceAware, ResidueIsTheErrorOfTheLastPrediction) {
  const Seen seen = watch(aware(0.6));
  EXPECT_GT(seen.checked_residue, 50);
  EXPECT_LT(seen.max_residue_error, 1e-9 * seen.max_residue);
  // One period's change of the estimate, well below the estimate itself.
  EXPECT_LT(seen.max_residue, 0.5 * seen.max_w);
}

}  // namespace
}  // namespace gustguard
