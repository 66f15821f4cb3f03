#pragma once
// The wing side's own law for the ticks without a usable plan (the worker lost, stalled or cut
// off; docs/indi.md, "Degraded mode"): a discrete LQR on the nominal model linearised at the
// origin and sampled at the control period with the command held (zero-order hold), weighted
// as the NMPC's stage cost (docs/nmpc.md, "Formulations": Q_x on the scaled state, Q_u on the
// scaled input). It stands in for the plan: u0 = -K x_f, and the flap one period later under u0 as
// the plan's predicted deflection, so INDI goes on rejecting the disturbance around it exactly as
// around a plan. Computed once at construction; the per-tick work is a 5-element dot product.
#include <Eigen/Dense>

#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"

namespace gustguard::scheme {

class DegradedLaw {
 public:
  struct Weights {
    Eigen::Matrix<double, model::kNx, 1> q;  // state weights [1/unit^2]
    double r = 0.0;                          // input weight [1/rad^2]
  };
  // The NMPC's stage weights in SI units: Q_x ./ W_x^2 and Q_u / W_u^2 (nmpc::Ocp's scaling).
  static Weights nmpc_weights(double Q_u);

  DegradedLaw(const model::Params& p, double period_s, const Weights& w);

  // [rad] the command for filtered state x, inside the flap's limits.
  double u0(const model::State& x) const;
  // [rad] the flap deflection one period after the command u0 is applied from deflection beta.
  double beta_ref(double beta, double u0) const { return beta + (u0 - beta) * actuator_step_; }

  const Eigen::Matrix<double, 1, model::kNx>& gain() const { return K_; }
  // Spectral radius of the sampled closed loop A_d - B_d K (< 1: the linearisation is stable).
  double closed_loop_radius() const { return radius_; }

 private:
  Eigen::Matrix<double, 1, model::kNx> K_;
  double beta_max_;       // [rad]
  double actuator_step_;  // 1 - exp(-w_c T)
  double radius_ = 0.0;
};

}  // namespace gustguard::scheme
