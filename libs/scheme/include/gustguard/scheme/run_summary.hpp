#pragma once
// The closed-loop figures of a run's summary.json (solver statistics, residue supremum, online
// bound, saturation, fallbacks, slack), accumulated from per-tick records. The in-process
// StagedScheme and the DDS logger feed the same accumulator, so both report the same figures.
#include <nlohmann/json.hpp>
#include <vector>

#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_record.hpp"

namespace gustguard::scheme {

// q-quantile (0..1) of v by linear interpolation; 0 for an empty v.
double percentile(std::vector<double> v, double q);

class RunSummary {
 public:
  void add_solve(nmpc::SolveStatus status, int iterations, double solve_ms);
  void add_command(bool saturated, bool fallback);
  void add_residue(bool valid, double w_res_alpha);  // [rad/s^2]
  void add_bound(double wbar);                       // [rad/s^2] online bound published
  void add_slack(double slack_rad);                  // largest slack of the plan in use
  // Everything a tick record holds (the solve, the command and its plan, residue, bound).
  void add_tick(const TickRecord& r, bool online);

  // Writes nmpc.{solves,failures,mean_iterations,solve_ms_median,solve_ms_p99,solve_ms_max},
  // residue_alpha_sup, wbar_offline (null when online), wbar_online_mean, wbar_online_max,
  // command_saturation_share, fallback_ticks, max_slack_deg; with a gust preview law also
  // preview.{solves,fallback_solves}.
  void write(nlohmann::json* summary, bool online, double wbar_offline) const;

 private:
  std::vector<double> solve_ms_;
  long time_limited_ = 0;  // of the failures: stopped by the solve budget (realtime)
  long failures_ = 0, iterations_ = 0, commands_ = 0, saturated_ = 0, fallbacks_ = 0;
  double residue_sup_ = 0.0, bound_sum_ = 0.0, bound_max_ = 0.0, max_slack_ = 0.0;
  long bounds_ = 0;
  // Solves with a gust preview law (Plan::preview_steps >= 0), and those without a fresh one.
  long preview_solves_ = 0, preview_fallbacks_ = 0;
};

}  // namespace gustguard::scheme
