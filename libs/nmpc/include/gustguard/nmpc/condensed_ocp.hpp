#pragma once
// The NMPC's NLP in single-shooting (condensed) form: the same problem as Ocp (docs/nmpc.md
// "Formulations") with the states eliminated by forward simulation from the measurement.
//
// Variables: w = [u~_0 .. u~_{N-1} | s_1 .. s_N] (u~ = u / W_u; slack in rad).
// Constraints (the pitch rows of Ocp, now nonlinear in w):
//   row 2(i-1)     : alpha_i(w) - s_i <= hi_i
//   row 2(i-1) + 1 : alpha_i(w) + s_i >= lo_i
// The flap bound |beta_i| <= beta_max is not a row: beta follows beta_c through the first-order
// actuator, and RK4 of beta' = w_c (beta_c - beta) with w_c h < 1 makes beta_{i+1} a convex
// combination of beta_i and u_i, so |u| <= beta_max and |beta_0| <= beta_max imply it.
// First derivatives from forward sensitivities S_i = dx~_i/du~ (the Jacobian is dense lower
// triangular); the exact Hessian is Z' H_ms Z, H_ms the multiple-shooting stage Hessians at the
// defect multipliers of an adjoint sweep and Z = [S_i; e_i] (exact, because the adjoint makes
// the multiple-shooting Lagrangian stationary in the states); Gauss-Newton keeps the cost part.
#include <vector>

#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/ocp.hpp"

namespace gustguard::nmpc {

class CondensedOcp {
 public:
  CondensedOcp(const model::Params& p, const OcpConfig& c);

  // The multiple-shooting Ocp holds the model, the bounds and the measured state.
  Ocp& ms() { return ms_; }
  const Ocp& ms() const { return ms_; }
  int horizon() const { return N_; }
  int n() const { return 2 * N_; }
  int m() const { return 2 * N_; }
  int iu(int i) const { return i; }           // u~_i, i = 0..N-1
  int is(int i) const { return N_ + i - 1; }  // s_i, i = 1..N
  int nnz_jacobian() const { return N_ * (N_ + 1) + 2 * N_; }
  int nnz_hessian(HessianMode mode) const;

  void variable_bounds(double* wl, double* wu) const;
  void constraint_bounds(double* gl, double* gu) const;

  void invalidate() { have_states_ = have_jac_ = false; }
  double objective(const double* w);
  void objective_gradient(const double* w, double* g);
  void constraints(const double* w, double* g);
  void jacobian_structure(int* irow, int* jcol) const;
  void jacobian(const double* w, double* v);
  void hessian_structure(HessianMode mode, int* irow, int* jcol) const;
  void hessian(HessianMode mode, const double* w, double sigma, const double* lambda, double* v);

  // Cold guess: u = 0, slack = the violation of the simulated pitch.
  void initial_guess(double* w);
  // Sets the slacks of w to the violation of the pitch simulated under w's inputs.
  void slacks_from_violation(double* w);
  // The simulated state x_i (SI) under w, i = 0..N.
  const model::State& state(const double* w, int i);
  double input(const double* w, int i) const { return Ocp::kWu * w[iu(i)]; }

 private:
  using Sens = Eigen::Matrix<double, model::kNx, Eigen::Dynamic>;
  void ensure(const double* w, bool jac);

  Ocp ms_;
  int N_;
  bool have_states_ = false, have_jac_ = false;
  std::vector<double> wc_;             // the point the cache was computed at
  std::vector<model::State> X_;        // x_0 .. x_N (SI)
  std::vector<double> zs_;             // (x~_i, u~_i) per stage, 6 doubles each
  std::vector<Ocp::StageJacobian> J_;  // scaled stage Jacobians [A~ B~]
  std::vector<Sens> S_;                // dx~_i/du~, 5 x N, i = 0..N
  std::vector<model::State> lam_;      // adjoint (defect multipliers), i = 0..N-1
  Eigen::MatrixXd H_;                  // reduced Hessian, N x N
  Eigen::Matrix<double, Ocp::kStage, Eigen::Dynamic> Z_, HZ_;  // scratch, 6 x N
};

}  // namespace gustguard::nmpc
