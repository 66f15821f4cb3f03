#include "gustguard/scheme/tick_record.hpp"

#include <algorithm>

namespace gustguard::scheme {

void record_solve(const nmpc::Plan& solved, TickRecord* r) {
  r->solved = true;
  r->status = solved.status;
  r->iterations = solved.iterations;
  r->solve_ms = solved.solve_ms;
  r->preview_steps = solved.preview_steps;
}

void record_plan_in_use(const nmpc::Plan& used, long age, int step, TickRecord* r) {
  r->plan_tick = used.tick;
  r->plan_age = age;
  r->wbar_used = used.wbar;
  const int j = std::clamp(step, 0, nmpc::kMaxHorizon);
  r->alpha_pred_1 = used.alpha_at(j);
  const int i = std::clamp(j, 0, std::max(0, used.horizon - 1));
  r->alpha_lo_1 = used.alpha_lo[static_cast<size_t>(i)];
  r->alpha_hi_1 = used.alpha_hi[static_cast<size_t>(i)];
  r->slack_1 = used.slack[static_cast<size_t>(i)];
  r->max_slack = 0.0;
  for (int s = 0; s < used.horizon; ++s) {
    r->max_slack = std::max(r->max_slack, used.slack[static_cast<size_t>(s)]);
  }
}

const std::vector<std::string>& tick_columns() {
  static const std::vector<std::string> c = {
      "alpha_pred_1", "solve_ms", "w_alpha",     "w_res_alpha", "wbar_used",
      "wbar_online",  "u0",       "beta_d",      "alpha_lo_1",  "alpha_hi_1",
      "slack_1",      "plan_age", "nmpc_status", "fallback"};
  return c;
}

void tick_values(const TickRecord& r, std::vector<double>* out) {
  *out = {r.alpha_pred_1,
          r.solve_ms,
          r.residue.w_alpha,
          r.residue.w_res_alpha,
          r.wbar_used,
          r.bound_out,
          r.command.u0,
          r.command.beta_d,
          r.alpha_lo_1,
          r.alpha_hi_1,
          r.slack_1,
          static_cast<double>(r.plan_age),
          static_cast<double>(static_cast<int>(r.status)),
          r.command.fallback ? 1.0 : 0.0};
}

}  // namespace gustguard::scheme
