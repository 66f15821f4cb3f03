#pragma once
// The three controller stages of a tick, each of which a DDS service hosts on its own
// (architecture.md): the NMPC worker, INDI (which always issues the command), and the bound
// monitor. The in-process StagedScheme calls them in the lockstep order; the services call the
// same objects on samples received over DDS. No DDS here.
#include <memory>

#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/disturbance.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/tick_time.hpp"

namespace gustguard::scheme {

// What indi publishes each tick (command and residue topics).
struct CommandSample {
  long seq = -1;  // plant sample of the tick (10 k)
  long tick = -1;
  double beta_c = 0.0;     // [rad] flap command for samples seq+1 .. seq+10, inside the limits
  double u0 = 0.0;         // [rad] the plan's input for this tick (u*_j)
  double beta_ref = 0.0;   // [rad] the plan's flap deflection one step ahead (beta1*, or x*_{j+1})
  double beta_d = 0.0;     // [rad] INDI's desired deflection (eq. 22); = beta_ref without INDI
  double beta_f = 0.0;     // [rad] filtered flap deflection
  int plan_age = 0;        // [ticks] age of the plan used
  long plan_tick = -1;     // tick of the plan used (the newest usable, even too old), -1 none
  int plan_step = 0;       // the plan's step applied (u*_j, x*_{j+1}); = plan_age but for
                           // realtime.latency_compensation false
  int plan_source = 0;     // the worker whose plan was used
  bool saturated = false;  // the tanh law was within 1 % of a limit
  bool fallback = false;   // no usable plan: the documented safe law was used
  bool nonfinite = false;  // a non-finite input was met: u0, clamped, was commanded
};

struct ResidueSample {
  long seq = -1;
  long tick = -1;
  double w_h = 0.0, w_alpha = 0.0;          // [m/s^2], [rad/s^2] estimated disturbance (eq. 11)
  double w_res_h = 0.0, w_res_alpha = 0.0;  // [m/s^2], [rad/s^2] residue (eq. 14)
  bool valid = false;                       // false before INDI's filter has settled, or no INDI
};

// indi's disturbance estimate at a tick's sample, before its command: what the worker of the
// disturbance-aware scheme predicts with (a topic of its own over DDS, STATUS/architecture.md).
struct EstimateSample {
  long seq = -1;
  long tick = -1;
  double w_h = 0.0, w_alpha = 0.0;  // [m/s^2], [rad/s^2] estimated disturbance (eq. 11)
  bool valid = false;               // false before INDI's filter has settled
};

struct BoundSample {
  long seq = -1;
  long tick = -1;
  double wbar = 0.0;    // [rad/s^2] bound for the next tick's tightening
  int window_fill = 0;  // residues in the window
};

// The NMPC worker of one scenario: solves on its ticks (k % nmpc_period_ticks == 0).
class NmpcStage {
 public:
  virtual ~NmpcStage() = default;
  virtual bool solves_at(long tick) const = 0;
  // Solves for tick at.tick from state x (sample at.seq, time at.t) with bound wbar [rad/s^2]
  // (the scenario's offline value, or the online bound k-1) and indi's estimate of tick k (used
  // by the disturbance-aware scheme only; an invalid one is a zero estimate). Never throws:
  // failures are a status in the plan.
  virtual const nmpc::Plan& solve(const TickTime& at, const model::State& x, double wbar,
                                  const EstimateSample& estimate = {}) = 0;
  // A gust sensor's report (preview_nmpc; in seq order): the next solves predict with it.
  virtual void on_preview(const model::GustMeasurement& /*m*/) {}
  // One solve whose plan is dropped, then the next solve starts cold as the first one would:
  // touches every page and allocation of a solve before a realtime run starts.
  virtual void warm_up(const model::State& x, double wbar) = 0;
};
// time_limit_ms > 0: each solve stops after that long (status time_limit; the realtime worker).
std::unique_ptr<NmpcStage> make_nmpc_stage(const scenario::Scenario& s, double time_limit_ms = 0.0);

// INDI, or for nominal and robust NMPC the same path with compensation off (command = u*_j).
class IndiStage {
 public:
  virtual ~IndiStage() = default;
  // Every measured 1 kHz sample, in order.
  virtual void on_sample(long seq, double t, const model::State& measured) = 0;
  // The estimate from the samples up to at.seq (tick k's sample), before tick k's command: the
  // worker's input in the disturbance-aware scheme. The same numbers as the tick's residue.
  virtual EstimateSample estimate(const TickTime& at) const = 0;
  // Tick at.tick at sample at.seq: the newest plan (may be null: none yet), its age in ticks (a
  // plan older than realtime.plan_max_age_ms is not used) and the step of it to apply (-1: its age;
  // PlanUse::step).
  virtual CommandSample command(const TickTime& at, const nmpc::Plan* plan, int plan_age,
                                ResidueSample* residue, int step = -1) = 0;
};
std::unique_ptr<IndiStage> make_indi_stage(const scenario::Scenario& s);

// The online bound: sliding-window supremum of |w_res_alpha| (eq. 16).
class BoundStage {
 public:
  virtual ~BoundStage() = default;
  virtual BoundSample on_residue(const ResidueSample& r) = 0;
  virtual double initial() const = 0;  // bound "-1": before any residue
};
std::unique_ptr<BoundStage> make_bound_stage(const scenario::Scenario& s);

}  // namespace gustguard::scheme
