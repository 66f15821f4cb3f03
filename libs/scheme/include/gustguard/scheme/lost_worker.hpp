#pragma once
// The NMPC worker as indi sees it once it is gone: solves as the scenario's worker does until
// tick `lost_at`, then only failed plans (indi shifts the last usable plan for
// realtime.plan_max_age_ms, then takes the degraded law). A fault injected in-process, for the
// degraded mode's study (gustguard-study-degraded) and tests.
#include <memory>

#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {

class LostWorker final : public NmpcStage {
 public:
  LostWorker(const scenario::Scenario& s, long lost_at)
      : inner_(make_nmpc_stage(s)), lost_at_(lost_at) {}
  bool solves_at(long tick) const override { return inner_->solves_at(tick); }
  const nmpc::Plan& solve(const TickTime& at, const model::State& x, double wbar,
                          const EstimateSample& estimate = {}) override {
    if (at.tick < lost_at_) return inner_->solve(at, x, wbar, estimate);
    failed_ = nmpc::Plan{};
    failed_.tick = at.tick;
    failed_.seq = at.seq;
    failed_.t = at.t;
    failed_.status = nmpc::SolveStatus::kFailed;
    return failed_;
  }
  void warm_up(const model::State& x, double wbar) override { inner_->warm_up(x, wbar); }

 private:
  std::unique_ptr<NmpcStage> inner_;
  long lost_at_;
  nmpc::Plan failed_;
};

}  // namespace gustguard::scheme
