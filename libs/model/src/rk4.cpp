#include "gustguard/model/rk4.hpp"

namespace gustguard::model {
namespace {

// The model at RK4 evaluation j (0: start, 1: middle, 2: end) of the forcing.
State stage(const WingModel& m, const State& x, double beta_c, const StepForcing& f, int j,
            StateJacobian* A, InputJacobian* B) {
  State k = m.derivative(x, beta_c, f.gust_mps[j], A, B);
  if (f.has_accel) {
    k[kHdot] += f.accel[j][0];
    k[kAlphadot] += f.accel[j][1];
  }
  return k;
}

}  // namespace

State rk4_step(const WingModel& m, const State& x, double beta_c, double dt, const StepForcing& f,
               StateJacobian* A, InputJacobian* B) {
  if (A == nullptr && B == nullptr) {
    const State k1 = stage(m, x, beta_c, f, 0, nullptr, nullptr);
    const State k2 = stage(m, x + 0.5 * dt * k1, beta_c, f, 1, nullptr, nullptr);
    const State k3 = stage(m, x + 0.5 * dt * k2, beta_c, f, 1, nullptr, nullptr);
    const State k4 = stage(m, x + dt * k3, beta_c, f, 2, nullptr, nullptr);
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  // Chain rule through the four stages: dk_j = A_j (dx + c_j dt dk_{j-1}) + B_j du, with the
  // stage's own Jacobians (the added acceleration does not depend on x or u).
  StateJacobian A1, A2, A3, A4;
  InputJacobian B1, B2, B3, B4;
  const State k1 = stage(m, x, beta_c, f, 0, &A1, &B1);
  const State k2 = stage(m, x + 0.5 * dt * k1, beta_c, f, 1, &A2, &B2);
  const State k3 = stage(m, x + 0.5 * dt * k2, beta_c, f, 1, &A3, &B3);
  const State k4 = stage(m, x + dt * k3, beta_c, f, 2, &A4, &B4);
  const StateJacobian I = StateJacobian::Identity();
  if (A != nullptr) {
    const StateJacobian K1x = A1;
    const StateJacobian K2x = A2 * (I + 0.5 * dt * K1x);
    const StateJacobian K3x = A3 * (I + 0.5 * dt * K2x);
    const StateJacobian K4x = A4 * (I + dt * K3x);
    *A = I + (dt / 6.0) * (K1x + 2.0 * K2x + 2.0 * K3x + K4x);
  }
  if (B != nullptr) {
    const InputJacobian K1u = B1;
    const InputJacobian K2u = A2 * (0.5 * dt * K1u) + B2;
    const InputJacobian K3u = A3 * (0.5 * dt * K2u) + B3;
    const InputJacobian K4u = A4 * (dt * K3u) + B4;
    *B = (dt / 6.0) * (K1u + 2.0 * K2u + 2.0 * K3u + K4u);
  }
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

State rk4_step(const WingModel& m, const State& x, double beta_c, double t, double dt,
               const Gust& gust) {
  return rk4_step(m, x, beta_c, dt, StepForcing::of(gust, t, dt));
}

State rk4_steps(const WingModel& m, const State& x, double beta_c, double dt, int n,
                const StepForcing* forcing, StateJacobian* A, InputJacobian* B) {
  static const StepForcing kNone = StepForcing::none();
  State xs = x;
  if (A == nullptr && B == nullptr) {
    for (int s = 0; s < n; ++s) xs = rk4_step(m, xs, beta_c, dt, forcing ? forcing[s] : kNone);
    return xs;
  }
  // Phi = dx_s/dx_0 and Gam = dx_s/dbeta_c after s steps: Phi_{s+1} = P_s Phi_s,
  // Gam_{s+1} = P_s Gam_s + G_s with the step's own sensitivities P_s, G_s.
  StateJacobian Phi = StateJacobian::Identity();
  InputJacobian Gam = InputJacobian::Zero();
  for (int s = 0; s < n; ++s) {
    StateJacobian Px;
    InputJacobian Pu;
    xs = rk4_step(m, xs, beta_c, dt, forcing ? forcing[s] : kNone, &Px, &Pu);
    Gam = Px * Gam + Pu;
    Phi = Px * Phi;
  }
  if (A != nullptr) *A = Phi;
  if (B != nullptr) *B = Gam;
  return xs;
}

}  // namespace gustguard::model
