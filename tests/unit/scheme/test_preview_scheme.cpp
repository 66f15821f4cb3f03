// preview_nmpc's stages in-process: the worker's plan carries the previewed gust as far as the
// sensor's reports reach (lead / step + 1 steps) and INDI's estimate of the same tick; at age 0
// indi foresees exactly that estimate, so it adds nothing to the plan (the lag of its estimate
// behind the previewed acceleration is not rejected); a stale preview is no preview.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "scenarios.hpp"

namespace gustguard {
namespace {

struct Seen {
  long solves = 0, full = 0, none = 0, checked = 0;
  double max_plan_w_error = 0.0;  // [rad/s^2]
  double max_beta_d_error = 0.0;  // [rad]
  double max_preview_gust = 0.0;  // [m/s]
};

Seen watch(const scenario::Scenario& s, int expect_steps) {
  scheme::StagedScheme sch(s);
  Seen seen;
  sch.set_tick_observer([&](const scheme::TickRecord& r, const nmpc::Plan* p) {
    if (p == nullptr || !p->usable()) return;
    ++seen.solves;
    if (p->preview_steps == expect_steps) ++seen.full;
    if (p->preview_steps == 0) ++seen.none;
    for (int i = 0; i < p->preview_steps; ++i) {
      seen.max_preview_gust = std::max(seen.max_preview_gust, std::fabs(p->preview_gust[i]));
    }
    if (!r.residue.valid) return;
    seen.max_plan_w_error =
        std::max(seen.max_plan_w_error, std::fabs(p->w_alpha - r.residue.w_alpha));
    if (r.command.plan_age == 0 && p->preview_steps > 0) {
      seen.max_beta_d_error =
          std::max(seen.max_beta_d_error, std::fabs(r.command.beta_d - r.command.beta_ref));
      ++seen.checked;
    }
  });
  sim::run(s, &sch);
  return seen;
}

TEST(PreviewScheme, PlanCarriesThePreviewAndIndiAddsNothingToAFreshPlan) {
  // 100 ms of lead over 10 ms steps: steps 0..10 have a preview.
  const Seen seen = watch(test::shipped_scenario("preview_nmpc_g4.yaml", 0.6), 11);
  EXPECT_EQ(seen.solves, 61);
  EXPECT_EQ(seen.full, 61);
  EXPECT_GT(seen.max_preview_gust, 3.5);  // the gust's peak 4 m/s at 0.25 s is in the preview
  EXPECT_EQ(seen.max_plan_w_error, 0.0);
  EXPECT_GT(seen.checked, 40);
  EXPECT_LT(seen.max_beta_d_error, 1e-12);
}

TEST(PreviewScheme, StalePreviewIsNoneAndTheDecayLawCarriesTheHorizon) {
  scenario::Scenario s = test::shipped_scenario("preview_nmpc_g4.yaml", 0.6);
  s.sensors.gust_preview.outage_start_s = 0.2;
  s.sensors.gust_preview.outage_s = 1.0;
  const Seen seen = watch(s, 11);
  // Reports stop after sample 199: the solves from 0.21 s (tick 21) on have none; tick 20's
  // newest report is 1 ms old, fresh, and reaches 0.299 s: 10 steps, not 11.
  EXPECT_EQ(seen.none, 40);
  EXPECT_EQ(seen.full, 20);
}

}  // namespace
}  // namespace gustguard
