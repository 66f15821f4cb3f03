// The logger's rebuild of a run (sim::RunLog) against the in-process runner: a run fed into a
// RunLog sample by sample, as the distributed logger receives it, gives the same trajectory and
// the same summary figures to the bit; and the pieces of the rebuild that stand in for holding
// the run in memory (the streamed CSV, the metrics in constant memory, the window of plans).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/sim/run_log.hpp"
#include "scenarios.hpp"

using namespace gustguard;

namespace {

using test::headline_scenario;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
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
  const scenario::Scenario s = headline_scenario(1.0);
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
  const scenario::Scenario s = headline_scenario(0.1);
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

// Incomplete is loud: a record missing truth rows says which and how many, and the trajectory's
// figures (the LCO among them) are not given as the run's but under over_gaps.
TEST(RunLog, AGappyRecordSaysWhatIsMissingAndGivesNoFigureOverTheGap) {
  const scenario::Scenario s = headline_scenario(1.0);
  sim::RunLog full(s);
  nlohmann::json in_process;
  run_into(s, &full, &in_process);
  EXPECT_TRUE(full.completeness()["record_complete"].get<bool>());
  EXPECT_EQ(full.completeness()["missing"]["truth_rows"], 0);
  EXPECT_TRUE(full.summary()["lco_pitch_amplitude_deg"].is_number());
  EXPECT_FALSE(full.summary().contains("over_gaps"));

  sim::RunLog gappy(s);
  auto truth = full.read_truth();
  sim::TruthSample t;
  while (truth->next(&t)) {
    if ((t.seq >= 200 && t.seq <= 299) || t.seq >= 990) continue;  // 100 + 11 rows lost
    gappy.add_truth(t);
    gappy.add_state(t.seq, 0);
  }
  const nlohmann::json c = gappy.completeness();
  EXPECT_FALSE(c["record_complete"].get<bool>()) << c.dump(2);
  EXPECT_EQ(c["missing"]["truth_rows"], 111);
  EXPECT_EQ(c["missing"]["state_seqs"], 111);
  EXPECT_EQ(c["missing"]["truth_gaps"], 2);
  EXPECT_EQ(c["missing"]["first_truth_gaps"], nlohmann::json::parse("[[200, 299], [990, 1000]]"));
  EXPECT_FALSE(c["end_of_run_seen"].get<bool>());
  const nlohmann::json sum = gappy.summary();
  EXPECT_TRUE(sum["lco_pitch_amplitude_deg"].is_null()) << sum.dump(2);
  EXPECT_TRUE(sum["peak_pitch_deg"].is_null());
  EXPECT_EQ(sum["over_gaps"]["missing_rows"], 111);
  EXPECT_TRUE(sum["over_gaps"]["lco_pitch_amplitude_deg"].is_number());
}

TEST(RunLog, StreamedCsvIsWriteTrajectoryCsvByteForByte) {
  const scenario::Scenario s = headline_scenario(0.3);
  sim::RunLog log(s);
  nlohmann::json in_process;
  const sim::Trajectory tr = run_into(s, &log, &in_process);
  const auto dir =
      std::filesystem::temp_directory_path() / ("gg_run_log_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  sim::write_trajectory_csv(tr, (dir / "whole.csv").string());
  {
    sim::TrajectoryCsv csv((dir / "streamed.csv").string(), sim::trajectory_columns(s));
    const sim::RunOutputs o =
        sim::rebuild_run(s, log, [&](const std::vector<double>& r) { csv.row(r); });
    csv.close();
    EXPECT_EQ(o.rows, static_cast<long>(tr.rows.size()));
  }
  const std::string whole = slurp((dir / "whole.csv").string());
  EXPECT_GT(whole.size(), 1000u);
  EXPECT_EQ(slurp((dir / "streamed.csv").string()), whole);
  std::filesystem::remove_all(dir);
}

TEST(RunLog, MetricsInConstantMemoryAreComputeMetricsToTheBit) {
  // The open loop in a strong gust: the pitch passes 20 deg (time above the limit counts), and a
  // run longer than the accumulator's 2 s tail.
  scenario::Scenario s = test::shipped_scenario("openloop_g4.yaml", 6.0);
  const sim::Trajectory tr = sim::run(s);
  for (double limit : {20.0, 2.0, 1e9}) {
    sim::MetricsAccumulator acc(limit);
    for (const auto& r : tr.rows) acc.add(r[0], r[1], r[2]);
    const sim::Metrics a = acc.metrics(), b = sim::compute_metrics(tr, limit);
    EXPECT_EQ(a.max_pitch_deg, b.max_pitch_deg) << limit;
    EXPECT_EQ(a.min_pitch_deg, b.min_pitch_deg) << limit;
    EXPECT_EQ(a.peak_pitch_deg, b.peak_pitch_deg) << limit;
    EXPECT_EQ(a.peak_plunge_m, b.peak_plunge_m) << limit;
    EXPECT_EQ(a.lco_pitch_amplitude_deg, b.lco_pitch_amplitude_deg) << limit;
    EXPECT_EQ(a.time_above_limit_s, b.time_above_limit_s) << limit;
  }
  EXPECT_GT(sim::compute_metrics(tr, 2.0).time_above_limit_s, 0.0);
  // No rows, and one row.
  sim::Trajectory one;
  one.columns = tr.columns;
  const sim::Metrics none = sim::MetricsAccumulator().metrics();
  EXPECT_EQ(none.peak_pitch_deg, 0.0);
  EXPECT_EQ(none.time_above_limit_s, 0.0);
  one.rows.push_back(tr.rows[100]);
  sim::MetricsAccumulator acc(0.0);
  acc.add(one.rows[0][0], one.rows[0][1], one.rows[0][2]);
  EXPECT_EQ(acc.metrics().lco_pitch_amplitude_deg,
            sim::compute_metrics(one, 0.0).lco_pitch_amplitude_deg);
  EXPECT_EQ(acc.metrics().time_above_limit_s, sim::compute_metrics(one, 0.0).time_above_limit_s);
}

namespace {
// The records the logger made when it held the whole run in maps: the reference the rebuild's
// window of plans must equal.
std::map<long, std::vector<double>> reference_columns(
    const scenario::Scenario& s, const std::map<std::pair<long, int>, nmpc::Plan>& plans,
    const std::map<long, scheme::CommandSample>& commands) {
  const scheme::TickOrder order(s);
  std::map<long, scheme::TickRecord> by_tick;
  auto at = [&](long k) -> scheme::TickRecord& {
    scheme::TickRecord& r = by_tick[k];
    r.tick = k;
    r.seq = order.seq_of(k);
    return r;
  };
  long solved = -1;
  for (const auto& [key, p] : plans) {
    if (key.first == solved) continue;
    solved = key.first;
    scheme::record_solve(p, &at(key.first));
  }
  for (const auto& [k, c] : commands) {
    scheme::TickRecord& r = at(k);
    r.command = c;
    r.has_command = true;
    auto used = plans.find(std::make_pair(c.plan_tick, c.plan_source));
    if (used == plans.end()) used = plans.lower_bound(std::make_pair(c.plan_tick, 0));
    if (used != plans.end() && used->first.first != c.plan_tick) used = plans.end();
    if (c.plan_tick >= 0 && used != plans.end())
      scheme::record_plan_in_use(used->second, c.plan_age, c.plan_step, &r);
  }
  std::map<long, std::vector<double>> out;
  for (const auto& [k, r] : by_tick) scheme::tick_values(r, &out[k]);
  return out;
}
}  // namespace

TEST(RunLog, AStoppedWorkersLastPlanIsFoundOutsideTheWindow) {
  // The worker "stops" after tick 50: every later command uses plan 50, 12 s later still (beyond
  // the rebuild's 10 s window of plans); a standby's plan of tick 40 only, and plans arriving
  // out of order, repeated.
  const scenario::Scenario s = headline_scenario(12.0);
  scheme::StagedScheme sch(s);
  std::map<std::pair<long, int>, nmpc::Plan> plans;
  std::map<long, scheme::CommandSample> commands;
  sch.set_tick_observer([&](const scheme::TickRecord& r, const nmpc::Plan* solved) {
    if (solved != nullptr && r.tick <= 50) plans.emplace(std::make_pair(r.tick, 0), *solved);
    if (solved != nullptr && r.tick == 40) {
      nmpc::Plan standby = *solved;
      standby.source = 1;
      standby.u[0] += 0.01;
      plans.emplace(std::make_pair(r.tick, 1), standby);
    }
    scheme::CommandSample c = r.command;
    if (r.tick > 50) {
      c.plan_tick = 50;
      c.plan_source = 0;
      c.plan_age = static_cast<int>(r.tick - 50);
      c.plan_step = std::min(c.plan_age, 14);
    }
    if (r.tick == 45) c.plan_tick = 40, c.plan_source = 1;  // the standby's
    if (r.tick == 46) c.plan_tick = 41, c.plan_source = 1;  // none from it: the primary's
    commands.emplace(r.tick, c);
  });
  const sim::Trajectory tr = sim::run(s, &sch);
  sim::RunLog log(s);
  for (auto it = plans.rbegin(); it != plans.rend(); ++it) log.add_plan(it->second, 0);
  for (const auto& [k, p] : plans) EXPECT_FALSE(log.add_plan(p, 0));
  for (const auto& [k, c] : commands) log.add_command(c, 0, 0);
  for (size_t i = 0; i < tr.rows.size(); ++i) {
    sim::TruthSample t;
    t.seq = static_cast<long>(i);
    t.t = tr.rows[i][0];
    log.add_truth(t);
  }
  const auto ref = reference_columns(s, plans, commands);
  const sim::Trajectory rebuilt = log.trajectory();
  ASSERT_EQ(rebuilt.rows.size(), tr.rows.size());
  const scheme::TickOrder order(s);
  long checked = 0;
  for (size_t i = 0; i < rebuilt.rows.size(); i += 10) {
    const long k = order.tick_of(static_cast<long>(i));
    const std::vector<double> extra(rebuilt.rows[i].begin() + 8, rebuilt.rows[i].end());
    ASSERT_EQ(extra, ref.at(k)) << "tick " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 1201);
  // The plan-in-use columns of a late tick are plan 50's, not none.
  std::vector<double> none;
  scheme::tick_values(scheme::TickRecord{}, &none);
  EXPECT_NE(ref.at(1150), none);
}
