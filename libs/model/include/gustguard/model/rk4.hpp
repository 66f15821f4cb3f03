#pragma once
// The project's one integrator: classic RK4 of the wing model with the flap command held over
// the step, optionally with its sensitivities. The plant (libs/sim), the NMPC's shooting map
// (libs/nmpc), the prescient bound (libs/study), the benchmark and the tests all step the wing
// through these functions (docs/model.md, "Integration").
#include <Eigen/Dense>
#include <array>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/model/wing_model.hpp"

namespace gustguard::model {

// What acts on the wing over one step besides the flap command, sampled where RK4 evaluates the
// model: at the step's start, its middle (stages 2 and 3) and its end.
struct StepForcing {
  std::array<double, 3> gust_mps = {0.0, 0.0, 0.0};  // [m/s] g_w at t, t + dt/2, t + dt
  // [m/s^2, rad/s^2] a term added to [h'', alpha''] at the same three times: a disturbance a
  // test injects, or the disturbance estimate a prediction carries. Ignored unless has_accel, so
  // that a forcing without it adds nothing, not even a signed zero.
  std::array<Eigen::Vector2d, 3> accel = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                          Eigen::Vector2d::Zero()};
  bool has_accel = false;

  // No gust, no added acceleration: the controllers' nominal model.
  static StepForcing none() { return {}; }
  // The 1-cos gust over the step [t, t + dt].
  static StepForcing of(const Gust& g, double t, double dt) {
    StepForcing f;
    f.gust_mps = {g.velocity(t), g.velocity(t + 0.5 * dt), g.velocity(t + dt)};
    return f;
  }
  // An acceleration held over the step, no gust.
  static StepForcing held(const Eigen::Vector2d& a) {
    StepForcing f;
    f.accel = {a, a, a};
    f.has_accel = true;
    return f;
  }
};

// One RK4 step of length dt [s] from x under beta_c held. With A (and/or B) it also gives the
// step's sensitivities A = dx_{n+1}/dx_n and B = dx_{n+1}/dbeta_c, by the chain rule through the
// four stages from the model's analytic Jacobians; the state is the same with or without them.
State rk4_step(const WingModel& m, const State& x, double beta_c, double dt, const StepForcing& f,
               StateJacobian* A = nullptr, InputJacobian* B = nullptr);

// The plant's step: the gust of `gust` over [t, t + dt].
State rk4_step(const WingModel& m, const State& x, double beta_c, double t, double dt,
               const Gust& gust);

// n RK4 steps of dt [s] each under beta_c held (a shooting interval of n dt), forcing[s] acting
// over step s (nullptr: no forcing on any step). A and B are the sensitivities of the whole
// interval, dx_n/dx_0 and dx_n/dbeta_c, composed step by step.
State rk4_steps(const WingModel& m, const State& x, double beta_c, double dt, int n,
                const StepForcing* forcing, StateJacobian* A = nullptr, InputJacobian* B = nullptr);

}  // namespace gustguard::model
