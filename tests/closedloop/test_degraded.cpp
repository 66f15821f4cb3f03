// The wing without its optimiser (docs/indi.md, "Degraded mode"): the NMPC worker lost for good
// mid-gust, in-process. The degraded law removes the LCO and keeps the peak no higher than open
// loop's (or than the scheme's own with its worker, where the scheme itself exceeds open loop:
// nominal NMPC, by 0.001 deg); the zero plan it replaces leaves the LCO in place.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/lost_worker.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "run_helpers.hpp"
#include "scenarios.hpp"

using namespace gustguard;

namespace {

nlohmann::json run_lost(scenario::Scenario s, long lost_at) {
  scheme::StagedScheme sch(s, std::make_unique<scheme::LostWorker>(s, lost_at),
                           scheme::make_indi_stage(s), scheme::make_bound_stage(s));
  const sim::Trajectory tr = sim::run(s, &sch);
  nlohmann::json j = sim::summary_json(s, tr);
  sch.summarize(&j);
  return j;
}

double open_loop_peak(scenario::Scenario s) {
  s.controller.scheme = "open_loop";
  return sim::compute_metrics(sim::run(s)).peak_pitch_deg;
}

}  // namespace

class WorkerLostForGood : public ::testing::TestWithParam<const char*> {};

TEST_P(WorkerLostForGood, DegradedLawRemovesTheLcoAndKeepsThePeak) {
  const scenario::Scenario s = test::shipped_scenario(GetParam());
  const double limit =
      std::max(open_loop_peak(s), run_lost(s, 1L << 40)["peak_pitch_deg"].get<double>());
  for (long lost_at : {30L, 60L}) {  // mid-gust (0.3 s) and just after its peak
    const nlohmann::json j = run_lost(s, lost_at);
    EXPECT_LT(j["lco_pitch_amplitude_deg"].get<double>(), 0.5) << "lost at tick " << lost_at;
    EXPECT_LE(j["peak_pitch_deg"].get<double>(), limit + 1e-9) << "lost at tick " << lost_at;
    EXPECT_GT(j["fallback_ticks"].get<long>(), 400);  // the rest of the run on the degraded law
  }
}

INSTANTIATE_TEST_SUITE_P(Schemes, WorkerLostForGood,
                         ::testing::Values("indi_robust_nmpc_online_g4.yaml", "robust_nmpc_g4.yaml",
                                           "nmpc_100hz_g4.yaml"));

TEST(WorkerLostForGoodZeroPlan, LeavesTheLcoInPlace) {
  scenario::Scenario s = test::headline_scenario();
  s.degraded.law = "zero_plan";
  EXPECT_GT(run_lost(s, 30)["lco_pitch_amplitude_deg"].get<double>(), 4.0);
}
