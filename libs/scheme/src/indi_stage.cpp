// The indi stage (architecture.md: the service that filters every state sample and issues the
// command in every closed-loop scheme). docs/indi.md describes the laws and the fallback.
#include <cmath>
#include <memory>

#include "gustguard/indi/command_law.hpp"
#include "gustguard/indi/disturbance_estimator.hpp"
#include "gustguard/indi/sensor_filter.hpp"
#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {
namespace {

// Residues before the filter has settled from its start are not a disturbance estimate yet.
constexpr double kSettleBand = 0.02;

class IndiStageImpl final : public IndiStage {
 public:
  explicit IndiStageImpl(const scenario::Scenario& s)
      : filter_(indi::FilterConfig{s.indi.filter_order, s.indi.filter_cutoff_hz,
                                   s.indi.filter_damping, s.dt_s}),
        estimator_(s.params),
        compensate_(s.controller.scheme == "indi_robust_nmpc"),
        k_u_(s.indi.k_u),
        limit_(s.params.beta_max),
        period_ms_(1e3 * s.controller.control_period_s),
        max_age_ms_(s.realtime.plan_max_age_ms),
        settle_samples_(
            static_cast<long>(std::ceil(filter_.settling_time_s(kSettleBand) / s.dt_s))) {}

  void on_sample(long /*seq*/, double /*t*/, const model::State& measured) override {
    filter_.update(measured);
  }

  CommandSample command(long tick, long seq, const nmpc::Plan* plan, int plan_age,
                        ResidueSample* residue) override {
    CommandSample c;
    c.seq = seq;
    c.tick = tick;
    c.plan_age = plan_age;
    c.plan_tick = plan != nullptr ? plan->tick : -1;
    c.beta_f = filter_.beta_f();

    // The plan as it stands j ticks after its solve; without one, the documented fallback: a zero
    // plan (u0 = 0, beta_ref = 0), i.e. INDI alone where INDI is on, zero deflection where off.
    // A horizon outside 1..kMaxHorizon (a corrupt sample) would index outside the plan's arrays.
    const bool usable = plan != nullptr && plan->usable() && plan->horizon >= 1 &&
                        plan->horizon <= nmpc::kMaxHorizon && plan_age >= 0 &&
                        plan_age * period_ms_ <= max_age_ms_ + 1e-9;
    c.fallback = !usable;
    c.u0 = usable ? plan->u_at(plan_age) : 0.0;
    c.beta_ref = usable ? plan->beta_at(plan_age) : 0.0;

    const Eigen::Vector2d w = filter_.started() ? estimator_.estimate(filter_.x(), filter_.xdot())
                                                : Eigen::Vector2d::Zero();  // [m/s^2, rad/s^2]
    indi::Command cmd;
    if (compensate_) {
      c.beta_d = indi::desired_deflection(estimator_.g(), c.beta_ref, w);
      cmd = indi::bounded_command(c.u0, c.beta_d, c.beta_f, k_u_, limit_);
    } else {
      c.beta_d = c.beta_ref;
      cmd = indi::clamped_command(c.u0, limit_);
    }
    c.beta_c = cmd.u_c;
    c.saturated = cmd.saturated;
    c.nonfinite = cmd.nonfinite;

    if (residue != nullptr) {
      const Eigen::Vector2d r = indi::residue(w, estimator_.g(), c.beta_f, c.beta_ref);
      residue->seq = seq;
      residue->tick = tick;
      residue->w_h = w[0];
      residue->w_alpha = w[1];
      residue->w_res_h = r[0];
      residue->w_res_alpha = r[1];
      // Valid once the filter has run for its settling time from its first sample and the
      // numbers are finite; in every scheme this stage runs (the residue of a compensation-off
      // scheme is its total disturbance against the plan, reported beside INDI's).
      residue->valid = filter_.started() && filter_.samples() >= settle_samples_ && r.allFinite() &&
                       w.allFinite();
    }
    return c;
  }

 private:
  indi::SensorFilter filter_;
  indi::DisturbanceEstimator estimator_;
  bool compensate_;
  double k_u_;         // [-]
  double limit_;       // [rad]
  double period_ms_;   // [ms] control period
  double max_age_ms_;  // [ms] oldest plan still used
  long settle_samples_;
};

}  // namespace

std::unique_ptr<IndiStage> make_indi_stage(const scenario::Scenario& s) {
  return std::make_unique<IndiStageImpl>(s);
}

}  // namespace gustguard::scheme
