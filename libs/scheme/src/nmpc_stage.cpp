// The NMPC worker stage (architecture.md): solves the NLP of libs/nmpc on its ticks. The same
// object runs in-process (StagedScheme) and inside the gustguard-nmpc service.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "gustguard/indi/model_correction.hpp"
#include "gustguard/nmpc/from_scenario.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"

namespace gustguard::scheme {
namespace {

class NmpcStageImpl final : public NmpcStage {
 public:
  NmpcStageImpl(const scenario::Scenario& s, double time_limit_ms)
      : order_(s),
        solver_(s.params, options(s, time_limit_ms)),
        correction_(
            s.controller.model_correction.on()
                ? std::make_unique<indi::ModelCorrection>(s.params, s.controller.control_period_s,
                                                          s.controller.model_correction.memory_s)
                : nullptr),
        preview_on_(s.controller.nmpc.disturbance_law == "preview"),
        stale_samples_(1e-3 * s.sensors.gust_preview.stale_ms / s.dt_s) {
    if (preview_on_) {
      preview_.set_smoothing(1e-3 * s.scheme_params.at("smooth_ms"));
      preview_.set_deadband(s.scheme_params.at("deadband_mps"));
    }
  }

  static nmpc::SolverOptions options(const scenario::Scenario& s, double time_limit_ms) {
    nmpc::SolverOptions o = nmpc::solver_options(s.controller, s.gust);
    o.time_limit_ms = time_limit_ms;
    return o;
  }

  bool solves_at(long tick) const override { return order_.worker_solves_at(tick); }

  const nmpc::Plan& solve(const TickTime& at, const model::State& x, double wbar,
                          const EstimateSample& estimate) override {
    const long tick = at.tick;
    // Solver::solve reports failures as a status; the guard keeps any other surprise (e.g. an
    // allocation failure) out of the control loop as well.
    try {
      nmpc::DisturbanceInput d;
      if (estimate.valid) d.w = {estimate.w_h, estimate.w_alpha};
      if (correction_) {
        // The same update as INDI's (indi_stage.cpp), from the same numbers: the prediction
        // uses the corrected model, and carries only what that model does not explain.
        if (tick > corrected_tick_ && estimate.valid && d.w.allFinite()) {
          correction_->update(x, d.w);
          corrected_tick_ = tick;
          solver_.set_model(correction_->corrected());
        }
        if (estimate.valid) d.w -= correction_->explained(x);
      }
      d.t_s = at.t;
      // A preview is fresh while its newest report is at most stale_ms older than the state;
      // without one the decay law carries the whole horizon (counted: Plan::preview_steps 0).
      const bool fresh = preview_on_ && !preview_.empty() &&
                         static_cast<double>(at.seq - preview_.newest_seq()) <= stale_samples_;
      if (fresh) d.preview = &preview_;
      plan_ = solver_.solve(x, wbar, d);
      if (preview_on_) record_preview(d, &plan_);
    } catch (const std::exception& e) {
      fail(tick, e.what());
    } catch (...) {
      fail(tick, "an exception that is not a std::exception");
    }
    plan_.seq = at.seq;
    plan_.tick = tick;
    plan_.t = at.t;
    return plan_;
  }

  void on_preview(const model::GustMeasurement& m) override {
    if (preview_on_) preview_.add(m);
  }

  void warm_up(const model::State& x, double wbar) override {
    try {
      solver_.solve(x, wbar);
    } catch (const std::exception& e) {
      report(-1, e.what());
    } catch (...) {
      report(-1, "an exception that is not a std::exception");
    }
    solver_.reset();
  }

 private:
  // A solve that threw is a failed plan (indi shifts the previous one); the solver starts cold.
  void fail(long tick, const char* what) {
    report(tick, what);
    plan_ = solver_.plan();
    plan_.status = nmpc::SolveStatus::kFailed;
    solver_.reset();
  }
  // The message on stderr (the service's log): the first ten, then one in a thousand, so that a
  // solver throwing at every tick does not flood it. tick -1: the warm-up solve.
  void report(long tick, const char* what) {
    const long n = ++thrown_;
    if (n <= 10 || n % 1000 == 0) {
      std::fprintf(stderr, "NMPC solve at tick %ld threw (%ld so far): %s\n", tick, n, what);
    }
  }
  // What the plan's prediction took from the preview, for indi (Plan::preview_steps): the
  // previewed gust at each step's start while the reports reach it.
  static void record_preview(const nmpc::DisturbanceInput& d, nmpc::Plan* p) {
    p->preview_steps = 0;
    p->preview_gust.fill(0.0);
    if (d.preview == nullptr) return;
    for (int i = 0; i < p->horizon; ++i) {
      double g = 0.0;  // [m/s]
      if (!d.preview->gust_at(d.t_s + i * p->step_s, &g)) break;
      p->preview_gust[static_cast<size_t>(i)] = g;
      p->preview_steps = i + 1;
    }
  }

  TickOrder order_;
  nmpc::Solver solver_;
  nmpc::Plan plan_;
  std::unique_ptr<indi::ModelCorrection> correction_;  // null: the model as given
  long corrected_tick_ = -1;
  bool preview_on_;
  double stale_samples_;  // [1 kHz samples] sensors.gust_preview.stale_ms
  nmpc::GustPreview preview_;
  long thrown_ = 0;  // solves that threw
};

}  // namespace

std::unique_ptr<NmpcStage> make_nmpc_stage(const scenario::Scenario& s, double time_limit_ms) {
  return std::make_unique<NmpcStageImpl>(s, time_limit_ms);
}

}  // namespace gustguard::scheme
