#include "gustguard/scheme/staged_scheme.hpp"

#include <algorithm>
#include <cmath>

#include "gustguard/scheme/run_summary.hpp"

namespace gustguard::scheme {

StagedScheme::StagedScheme(const scenario::Scenario& s)
    : StagedScheme(s, make_nmpc_stage(s), make_indi_stage(s), make_bound_stage(s)) {}

StagedScheme::StagedScheme(const scenario::Scenario& s, std::unique_ptr<NmpcStage> nmpc,
                           std::unique_ptr<IndiStage> indi, std::unique_ptr<BoundStage> bound)
    : name_(s.controller.scheme),
      samples_per_tick_(std::lround(s.controller.control_period_s / s.dt_s)),
      online_(s.controller.wbar_online),
      wbar_offline_(s.controller.wbar),
      nmpc_(std::move(nmpc)),
      indi_(std::move(indi)),
      bound_(std::move(bound)) {
  bound_prev_ = bound_->initial();
  ticks_.reserve(static_cast<size_t>(s.samples() / samples_per_tick_ + 2));
}

void StagedScheme::on_sample(long seq, double t, const model::State& measured) {
  indi_->on_sample(seq, t, measured);
  if (seq % samples_per_tick_ == 0) latest_ = measured;  // the worker solves from state 10 k
}

TickOutput StagedScheme::on_tick(long k, long seq, double t) {
  TickRecord rec;
  rec.tick = k;
  rec.seq = seq;
  // 2. The worker solves from state 10k with bound k-1 (online) or the offline value.
  if (nmpc_->solves_at(k)) {
    const double wbar = online_ ? bound_prev_ : wbar_offline_;
    const nmpc::Plan& p = nmpc_->solve(k, seq, t, latest_, wbar);
    rec.solved = true;
    rec.status = p.status;
    rec.iterations = p.iterations;
    rec.solve_ms = p.solve_ms;
    // A plan that failed is treated as stale: indi keeps shifting the last usable one.
    if (p.usable()) {
      plan_ = p;
      have_plan_ = true;
      PlanPrediction pred{k, p.horizon, {}};
      for (int i = 0; i <= p.horizon; ++i) pred.alpha.push_back(p.x[i][model::kAlpha]);
      predictions_.push_back(std::move(pred));
    }
  }
  const int age = have_plan_ ? static_cast<int>(k - plan_.tick) : 0;
  // 3. indi: command and residue from every sample up to 10k and the plan in use.
  ResidueSample res;
  rec.command = indi_->command(k, seq, have_plan_ ? &plan_ : nullptr, age, &res);
  rec.residue = res;
  // 4. The bound monitor folds the residue in; the next solve uses it.
  const BoundSample b = bound_->on_residue(res);
  bound_prev_ = b.wbar;
  rec.bound_out = b.wbar;
  if (have_plan_) {
    rec.plan_tick = plan_.tick;
    rec.plan_age = age;
    rec.wbar_used = plan_.wbar;
    rec.alpha_pred_1 = plan_.alpha_at(age);
    const int i = std::clamp(age, 0, plan_.horizon - 1);
    rec.alpha_lo_1 = plan_.alpha_lo[i];
    rec.alpha_hi_1 = plan_.alpha_hi[i];
    rec.slack_1 = plan_.slack[i];
    for (int j = 0; j < plan_.horizon; ++j) rec.max_slack = std::max(rec.max_slack, plan_.slack[j]);
  }
  ticks_.push_back(rec);
  return {rec.command.beta_c};
}

std::vector<std::string> StagedScheme::columns() const {
  return {"alpha_pred_1", "solve_ms", "w_alpha",     "w_res_alpha", "wbar_used",
          "wbar_online",  "u0",       "beta_d",      "alpha_lo_1",  "alpha_hi_1",
          "slack_1",      "plan_age", "nmpc_status", "fallback"};
}

void StagedScheme::values(std::vector<double>* out) const {
  out->clear();
  if (ticks_.empty()) return;
  const TickRecord& r = ticks_.back();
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

void StagedScheme::summarize(nlohmann::json* summary) const {
  RunSummary sum;
  for (const TickRecord& r : ticks_) {
    if (r.solved) sum.add_solve(r.status, r.iterations, r.solve_ms);
    sum.add_command(r.command.saturated, r.command.fallback);
    sum.add_residue(r.residue.valid, r.residue.w_res_alpha);
    if (online_) sum.add_bound(r.bound_out);
    sum.add_slack(r.max_slack);
  }
  sum.write(summary, online_, wbar_offline_);
}

}  // namespace gustguard::scheme
