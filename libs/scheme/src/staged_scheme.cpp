#include "gustguard/scheme/staged_scheme.hpp"

#include "gustguard/scheme/run_summary.hpp"

namespace gustguard::scheme {

StagedScheme::StagedScheme(const scenario::Scenario& s)
    : StagedScheme(s, make_nmpc_stage(s), make_indi_stage(s), make_bound_stage(s)) {}

StagedScheme::StagedScheme(const scenario::Scenario& s, std::unique_ptr<NmpcStage> nmpc,
                           std::unique_ptr<IndiStage> indi, std::unique_ptr<BoundStage> bound)
    : name_(s.controller.scheme),
      order_(s),
      wbar_offline_(s.controller.wbar),
      nmpc_(std::move(nmpc)),
      indi_(std::move(indi)),
      bound_(std::move(bound)),
      bounds_(s),
      plans_(
          PlanHolder::Options{1, order_.plan_period_ticks(), 0, s.realtime.latency_compensation}) {
  ticks_.reserve(static_cast<size_t>(order_.last_tick() + 2));
  if (s.sensors.gust_preview.on) {
    gust_sensor_ =
        std::make_unique<model::GustSensor>(scenario::gust_sensor_config(s), s.gust, s.dt_s);
  }
}

void StagedScheme::on_sample(long seq, double t, const model::State& measured) {
  indi_->on_sample(seq, t, measured);
  if (gust_sensor_) {
    gust_sensor_->step(seq, [this](const model::GustMeasurement& m) { nmpc_->on_preview(m); });
  }
  if (order_.is_tick_sample(seq)) latest_ = measured;  // the worker solves from state 10 k
}

TickOutput StagedScheme::on_tick(const TickTime& at) {
  const long k = at.tick;
  TickRecord rec;
  rec.tick = k;
  rec.seq = at.seq;
  // 2. The worker solves from state 10k with bound k-1 (online) or the offline value.
  const nmpc::Plan* solved = nullptr;
  if (order_.worker_solves_at(k)) {
    const nmpc::Plan& p = nmpc_->solve(at, latest_, bounds_.for_solve(k), indi_->estimate(at));
    solved = &p;
    record_solve(p, &rec);
    // A plan that failed is treated as stale: indi keeps shifting the last usable one.
    if (plans_.offer(p, 0) == PlanOffer::kAccepted) {
      PlanPrediction pred{k, p.horizon, {}};
      for (int i = 0; i <= p.horizon; ++i) pred.alpha.push_back(p.x[i][model::kAlpha]);
      predictions_.push_back(std::move(pred));
    }
  }
  // 3. indi: command and residue from every sample up to 10k and the plan in use.
  const PlanUse use = plans_.use(k);
  rec.command = indi_->command(at, use.plan, static_cast<int>(use.age), &rec.residue, use.step);
  rec.has_command = rec.has_residue = true;
  if (use.plan != nullptr) record_plan_in_use(*use.plan, use.age, use.step, &rec);
  // 4. The bound monitor folds the residue in; the next solve uses it.
  const BoundSample b = bound_->on_residue(rec.residue);
  bounds_.offer(b.tick, b.wbar);
  rec.bound_out = b.wbar;
  rec.has_bound = true;
  ticks_.push_back(rec);
  if (observer_) observer_(rec, solved);
  return {rec.command.beta_c};
}

std::vector<std::string> StagedScheme::columns() const { return tick_columns(); }

void StagedScheme::values(std::vector<double>* out) const {
  out->clear();
  if (!ticks_.empty()) tick_values(ticks_.back(), out);
}

void StagedScheme::summarize(nlohmann::json* summary) const {
  RunSummary sum;
  for (const TickRecord& r : ticks_) sum.add_tick(r, bounds_.online());
  sum.write(summary, bounds_.online(), wbar_offline_);
}

}  // namespace gustguard::scheme
