// The indi stage (architecture.md: the service that filters every state sample and issues the
// command in every closed-loop scheme). docs/indi.md describes the laws and the fallback.
#include <cmath>
#include <memory>

#include "gustguard/indi/command_law.hpp"
#include "gustguard/indi/disturbance_estimator.hpp"
#include "gustguard/indi/model_correction.hpp"
#include "gustguard/indi/sensor_filter.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/from_scenario.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "gustguard/scheme/degraded_law.hpp"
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
        // The scheme table says whether INDI adds its estimate; but a plan that predicts with
        // the true gust (disturbance_aware_nmpc's study law gust_preview) knows the disturbance
        // exactly: INDI's lagging estimate would only fight it, so its input is commanded as it is.
        compensate_(scenario::scheme_info(s).indi_compensates &&
                    s.controller.nmpc.disturbance_law != "gust_preview"),
        law_(nmpc::solver_options(s.controller, s.gust).ocp.disturbance),
        model_(s.params),
        k_u_(s.indi.k_u),
        limit_(s.params.beta_max),
        period_ms_(1e3 * s.controller.control_period_s),
        max_age_ms_(s.realtime.plan_max_age_ms),
        settle_samples_(
            static_cast<long>(std::ceil(filter_.settling_time_s(kSettleBand) / s.dt_s))),
        degraded_(s.degraded.law == "lqr"
                      ? std::make_unique<DegradedLaw>(
                            s.params, s.controller.control_period_s,
                            degraded_weights(s.controller.nmpc.Q_u, s.degraded.input_weight_scale))
                      : nullptr),
        correction_(
            s.controller.model_correction.on()
                ? std::make_unique<indi::ModelCorrection>(s.params, s.controller.control_period_s,
                                                          s.controller.model_correction.memory_s)
                : nullptr) {}

  static DegradedLaw::Weights degraded_weights(double Q_u, double scale) {
    DegradedLaw::Weights w = DegradedLaw::nmpc_weights(Q_u);
    w.r *= scale;
    return w;
  }

  void on_sample(long /*seq*/, double /*t*/, const model::State& measured) override {
    filter_.update(measured);
    measured_ = measured;
  }

  EstimateSample estimate(const TickTime& at) const override {
    EstimateSample e;
    e.seq = at.seq;
    e.tick = at.tick;
    const Eigen::Vector2d w = current();
    e.w_h = w[0];
    e.w_alpha = w[1];
    e.valid = settled() && w.allFinite();
    return e;
  }

  CommandSample command(const TickTime& at, const nmpc::Plan* plan, int plan_age,
                        ResidueSample* residue, int step = -1) override {
    const long tick = at.tick;
    CommandSample c;
    c.seq = at.seq;
    c.tick = tick;
    c.plan_age = plan_age;
    c.plan_tick = plan != nullptr ? plan->tick : -1;
    c.plan_source = plan != nullptr ? plan->source : 0;
    c.plan_step = step >= 0 ? step : plan_age;
    c.beta_f = filter_.beta_f();

    // The plan as it stands j ticks after its solve; without one, the degraded mode
    // (docs/indi.md): the degraded law's command in the plan's place (or, with degraded.law
    // zero_plan, a zero plan: INDI alone where INDI is on, zero deflection where off). A horizon
    // outside 1..kMaxHorizon (a corrupt sample) would index outside the plan's arrays.
    const bool usable = plan != nullptr && plan->usable() && plan->horizon >= 1 &&
                        plan->horizon <= nmpc::kMaxHorizon && plan_age >= 0 &&
                        plan_age * period_ms_ <= max_age_ms_ + 1e-9;
    c.fallback = !usable;
    if (usable) {
      c.u0 = plan->u_at(c.plan_step);
      c.beta_ref = plan->beta_at(c.plan_step);
    } else if (degraded_ && filter_.started()) {
      c.u0 = degraded_->u0(filter_.x());
      c.beta_ref = degraded_->beta_ref(c.beta_f, c.u0);
    } else {
      c.u0 = 0.0;
      c.beta_ref = 0.0;
    }

    Eigen::Vector2d w = current();  // [m/s^2, rad/s^2]
    Eigen::Vector2d g = estimator_.g();
    if (correction_) {
      // Once per tick, from the numbers the worker has too (this tick's state sample and
      // estimate): both hold the same correction. INDI then acts on what the corrected model
      // does not explain, through the corrected flap.
      if (tick > corrected_tick_ && settled() && w.allFinite()) {
        correction_->update(measured_, w);
        corrected_tick_ = tick;
      }
      w -= correction_->explained(measured_);
      g = correction_->g();
    }
    // What INDI acts on: the estimate less what the plan's prediction already carries at this
    // age (zero for the nominal prediction and without a plan), so that a disturbance the plan
    // foresaw is not rejected twice. What the residue measures: the estimate less what the plan
    // in use over the last period foresaw for now, the error of that prediction (a fresh plan
    // solved from this very estimate foresees it exactly; its error shows only from here on).
    const bool aware = law_.law != nmpc::DisturbanceLaw::kNone;
    const Eigen::Vector2d unforeseen =
        w - (usable && aware ? foreseen(*plan, plan_age) : Eigen::Vector2d::Zero());
    const Eigen::Vector2d mispredicted =
        w - (last_ ? last_foreseen_next_ : Eigen::Vector2d::Zero());
    last_ = usable && aware;
    if (last_) last_foreseen_next_ = foreseen(*plan, plan_age + 1);
    indi::Command cmd;
    // The degraded mode rejects the disturbance with INDI in every scheme: the degraded law
    // alone does not remove the LCO (docs/indi.md, "Degraded mode").
    if (compensate_ || (!usable && degraded_ && filter_.started())) {
      c.beta_d = indi::desired_deflection(g, c.beta_ref, unforeseen);
      cmd = indi::bounded_command(c.u0, c.beta_d, c.beta_f, k_u_, limit_);
    } else {
      c.beta_d = c.beta_ref;
      cmd = indi::clamped_command(c.u0, limit_);
    }
    c.beta_c = cmd.u_c;
    c.saturated = cmd.saturated;
    c.nonfinite = cmd.nonfinite;

    if (residue != nullptr) {
      const Eigen::Vector2d r = indi::residue(mispredicted, g, c.beta_f, c.beta_ref);
      residue->seq = at.seq;
      residue->tick = tick;
      residue->w_h = w[0];
      residue->w_alpha = w[1];
      residue->w_res_h = r[0];
      residue->w_res_alpha = r[1];
      // Valid once the filter has run for its settling time from its first sample and the
      // numbers are finite; in every scheme this stage runs (the residue of a compensation-off
      // scheme is its total disturbance against the plan, reported beside INDI's).
      residue->valid = settled() && r.allFinite() && w.allFinite();
    }
    return c;
  }

 private:
  // [m/s^2, rad/s^2] The disturbance plan p's prediction carries `age` periods after its solve
  // (the gust preview: the true gust's acceleration then, at the filtered state; a sensor's
  // preview: the gust it carried at that step while the preview reached, the decay law after).
  Eigen::Vector2d foreseen(const nmpc::Plan& p, int age) const {
    if (law_.law == nmpc::DisturbanceLaw::kGustPreview) {
      const double t = p.t + age * p.step_s;  // [s]
      return model_.accel(filter_.x(), law_.gust.velocity(t)) - model_.accel(filter_.x(), 0.0);
    }
    nmpc::DisturbanceInput d;
    d.w = {p.w_h, p.w_alpha};
    if (law_.law == nmpc::DisturbanceLaw::kPreview && age >= 0 && age < p.preview_steps &&
        age < nmpc::kMaxHorizon) {
      // The estimate at the solve changed by what the previewed gust adds to it by this step,
      // both at the filtered state. In the estimate's own terms: INDI's estimate lags a gust
      // whose acceleration grows steeply (filter and differentiation), and set against the
      // previewed acceleration itself that lag would read as a disturbance to reject, which
      // the flap then adds (the peak above the open loop's).
      const double g0 = p.preview_gust[0], g = p.preview_gust[static_cast<size_t>(age)];  // [m/s]
      return d.w + model_.accel(filter_.x(), g) - model_.accel(filter_.x(), g0);
    }
    return nmpc::extrapolate(law_, d, age * p.step_s);
  }
  Eigen::Vector2d current() const {
    return filter_.started() ? estimator_.estimate(filter_.x(), filter_.xdot())
                             : Eigen::Vector2d::Zero();
  }
  bool settled() const { return filter_.started() && filter_.samples() >= settle_samples_; }

  indi::SensorFilter filter_;
  indi::DisturbanceEstimator estimator_;
  bool compensate_;
  nmpc::DisturbanceConfig law_;  // the worker's: how far a plan foresaw the disturbance
  model::WingModel model_;       // the gust preview's acceleration
  // What the plan applied at the last tick foresaw for this tick (last_: there was one).
  bool last_ = false;
  Eigen::Vector2d last_foreseen_next_ = Eigen::Vector2d::Zero();
  double k_u_;         // [-]
  double limit_;       // [rad]
  double period_ms_;   // [ms] control period
  double max_age_ms_;  // [ms] oldest plan still used
  long settle_samples_;
  std::unique_ptr<DegradedLaw> degraded_;              // null: the zero plan
  std::unique_ptr<indi::ModelCorrection> correction_;  // null: the model as given
  model::State measured_ = model::State::Zero();       // the newest sample
  long corrected_tick_ = -1;                           // the correction's last update
};

}  // namespace

std::unique_ptr<IndiStage> make_indi_stage(const scenario::Scenario& s) {
  return std::make_unique<IndiStageImpl>(s);
}

}  // namespace gustguard::scheme
