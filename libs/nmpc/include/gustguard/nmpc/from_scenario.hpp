#pragma once
// The solver options a scenario describes (controller.* keys). Header-only so that gg_nmpc does
// not depend on the scenario library; whoever includes this links gg_scenario.
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::nmpc {

// `gust`: the scenario's gust, which DisturbanceLaw::kGustPreview predicts with.
inline SolverOptions solver_options(const scenario::ControllerConfig& c,
                                    const model::Gust& gust = {}) {
  SolverOptions o;
  const scenario::NmpcConfig& n = c.nmpc;
  o.ocp.horizon = n.horizon_steps;
  o.ocp.step_s = n.step_s;
  o.ocp.rk4_substeps = n.rk4_substeps;
  o.ocp.Q_u = n.Q_u;
  o.ocp.slack_l1 = n.slack_l1;
  o.ocp.slack_l2 = n.slack_l2;
  o.ocp.tightening.lipschitz = c.tightening.lipschitz;
  o.ocp.tightening.limit_rad = model::deg2rad(c.tightening.limit_deg);
  o.ocp.tightening.margin_rad = model::deg2rad(c.tightening.margin_deg);
  o.ocp.formulation =
      n.single_shooting ? Formulation::kSingleShooting : Formulation::kMultipleShooting;
  o.hessian = n.hessian_exact ? HessianMode::kExact : HessianMode::kQuasiNewton;
  o.ocp.disturbance.law = n.disturbance_law == "hold"           ? DisturbanceLaw::kHold
                          : n.disturbance_law == "decay"        ? DisturbanceLaw::kDecay
                          : n.disturbance_law == "gust_preview" ? DisturbanceLaw::kGustPreview
                          : n.disturbance_law == "preview"      ? DisturbanceLaw::kPreview
                                                                : DisturbanceLaw::kNone;
  o.ocp.disturbance.decay_s = n.disturbance_decay_s;
  o.ocp.disturbance.gust = gust;
  o.max_iterations = n.max_iterations;
  o.tolerance = n.tolerance;
  return o;
}

}  // namespace gustguard::nmpc
