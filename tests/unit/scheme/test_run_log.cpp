// The logger's rebuild of a run (sim::RunLog) against the in-process runner: a run fed into a
// RunLog sample by sample, as the distributed logger receives it, gives the same trajectory and
// the same summary figures to the bit.
#include <gtest/gtest.h>

#include <string>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/sim/run_log.hpp"

using namespace gustguard;

namespace {

scenario::Scenario headline(double duration_s) {
  scenario::Scenario s = scenario::load_scenario(
      std::string(GUSTGUARD_SOURCE_DIR) + "/deploy/scenarios/indi_robust_nmpc_online_g4.yaml");
  s.duration_s = duration_s;
  return s;
}

// Runs s in-process and feeds every sample of the run into `log` as the logger would get them.
sim::Trajectory run_into(const scenario::Scenario& s, sim::RunLog* log, nlohmann::json* summary) {
  scheme::StagedScheme sch(s);
  sch.set_tick_observer([&](const scheme::TickRecord& r, const nmpc::Plan* solved) {
    if (solved != nullptr) log->add_plan(*solved, 0);
    log->add_command(r.command, 0, 0);
    log->add_residue(r.residue);
    log->add_bound(scheme::BoundSample{r.seq, r.tick, r.bound_out, 0});
  });
  const sim::Trajectory tr = sim::run(s, &sch);
  *summary = sim::summary_json(s, tr);
  sch.summarize(summary);
  const int ct = tr.column("t");
  for (size_t i = 0; i < tr.rows.size(); ++i) {
    const auto& row = tr.rows[i];
    sim::TruthSample t;
    t.seq = static_cast<long>(i);
    t.t = row[static_cast<size_t>(ct)];
    for (int j = 0; j < model::kNx; ++j) t.x[j] = row[static_cast<size_t>(1 + j)];
    t.beta_c = row[6];
    t.gust_mps = row[7];
    log->add_truth(t);
    log->add_state(t.seq, 1000 * i);
  }
  return tr;
}

}  // namespace

TEST(RunLog, RebuildsTheInProcessRunToTheBit) {
  const scenario::Scenario s = headline(1.0);
  sim::RunLog log(s);
  nlohmann::json in_process;
  const sim::Trajectory tr = run_into(s, &log, &in_process);
  const sim::Trajectory rebuilt = log.trajectory();
  ASSERT_EQ(rebuilt.columns, tr.columns);
  ASSERT_EQ(rebuilt.rows.size(), tr.rows.size());
  for (size_t i = 0; i < tr.rows.size(); ++i) {
    ASSERT_EQ(rebuilt.rows[i], tr.rows[i]) << "row " << i;
  }
  EXPECT_EQ(log.summary(rebuilt), in_process);
  EXPECT_EQ(log.completeness()["missing_state_seqs"], 0);
  EXPECT_TRUE(log.end_seen());
}

TEST(RunLog, SamplesOutsideTheRunAreRefusedAndBoundNothing) {
  const scenario::Scenario s = headline(0.1);
  sim::RunLog log(s);
  EXPECT_TRUE(log.add_state(0, 1));
  EXPECT_FALSE(log.add_state(0, 2));                 // repeated
  EXPECT_FALSE(log.add_state(900000000000000L, 3));  // far future
  EXPECT_FALSE(log.add_state(std::numeric_limits<long>::max(), 3));
  EXPECT_FALSE(log.add_state(-1, 3));
  scheme::CommandSample c;
  c.tick = 90000000000000L;
  EXPECT_FALSE(log.add_command(c, 0, 0));
  scheme::ResidueSample r;
  r.tick = 90000000000000L;
  EXPECT_FALSE(log.add_residue(r));
  EXPECT_EQ(log.refused(), 6u);
  EXPECT_EQ(log.newest_seq(), 0);
  // The end-of-run work covers the run's 101 samples, whatever arrived.
  EXPECT_EQ(log.completeness()["missing_state_seqs"], 100);
  EXPECT_EQ(log.trajectory().rows.size(), 0u);
}
