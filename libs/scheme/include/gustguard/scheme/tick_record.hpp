#pragma once
// What one control tick did, and the per-tick columns of trajectory.csv made from it. The
// in-process StagedScheme fills a record as it runs the tick; the logger of a distributed run
// fills the same record from the plan, command, residue and bound samples of the tick (libs/sim
// run_log.hpp). Both then write the columns and the summary figures from records, here.
#include <string>
#include <vector>

#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {

struct TickRecord {
  long tick = 0;
  long seq = 0;
  bool solved = false;     // a plan was solved on this tick (the status below is its)
  long plan_tick = -1;     // tick of the plan in use, -1 none
  long plan_age = 0;       // [ticks]
  double wbar_used = 0.0;  // [rad/s^2] bound the plan in use was solved with
  bool has_command = false, has_residue = false, has_bound = false;
  double bound_out = 0.0;  // [rad/s^2] online bound published on this tick
  CommandSample command;
  ResidueSample residue;
  nmpc::SolveStatus status = nmpc::SolveStatus::kNotSolved;
  int iterations = 0;
  double solve_ms = 0.0;      // [ms] this tick's solve (0 when none)
  int preview_steps = -1;     // this tick's solve: Plan::preview_steps (0: no fresh gust preview)
  double alpha_pred_1 = 0.0;  // [rad] the plan's pitch for this tick's end
  double alpha_lo_1 = 0.0, alpha_hi_1 = 0.0;  // [rad] tightened bound at that step
  double slack_1 = 0.0;                       // [rad]
  double max_slack = 0.0;                     // [rad] largest slack of the plan in use
};

// The tick's solve.
void record_solve(const nmpc::Plan& solved, TickRecord* r);
// The plan the tick's command used, `age` ticks after its tick, at step `step`.
void record_plan_in_use(const nmpc::Plan& used, long age, int step, TickRecord* r);

// The extra trajectory.csv columns of a staged scheme, and a record's values for them.
const std::vector<std::string>& tick_columns();
void tick_values(const TickRecord& r, std::vector<double>* out);

}  // namespace gustguard::scheme
