#pragma once
// The NMPC's nonlinear program (paper eq. 20, docs/nmpc.md, "Formulations"), independent of the
// solver: variables, bounds, cost, constraints and their exact derivatives. docs/nmpc.md describes
// it.
//
// Variables (all scaled, x~ = x ./ W_x, u~ = u / W_u; slack in rad):
//   z = [x~_0 u~_0 | x~_1 u~_1 | ... | x~_{N-1} u~_{N-1} | x~_N | s_1 .. s_N]
// Constraints:
//   rows 5i .. 5i+4 (i < N):  F(x_i, u_i) ./ W_x - x~_{i+1} = 0      (multiple shooting)
//   row 5N + 2(i-1)     :     alpha_i - s_i <= hi_i                   (tightened pitch, soft)
//   row 5N + 2(i-1) + 1 :     alpha_i + s_i >= lo_i
// F is RK4 on the nominal model (gust 0) with rk4_substeps steps per interval; with a
// disturbance law (OcpConfig::disturbance) interval i's F carries the disturbance the law
// extrapolates from the solve's estimate (disturbance.hpp), so F depends on i.
#include <array>
#include <vector>

#include "gustguard/model/types.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/disturbance.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/nmpc/tightened_bounds.hpp"

namespace gustguard::nmpc {

enum class HessianMode {
  kExact,        // cost + sum lambda_i * Hessian of the shooting map (central differences of the
                 // analytic Jacobian)
  kGaussNewton,  // cost Hessian only: constant, the constraint curvature is dropped
  kQuasiNewton   // Ipopt's limited-memory BFGS; eval_h is never called
};
const char* to_string(HessianMode m);

// How the NLP is posed (docs/nmpc.md "Formulations").
enum class Formulation {
  kMultipleShooting,  // states and inputs are variables, the dynamics are equality constraints
  kSingleShooting     // inputs and slacks only; the states by forward simulation (CondensedOcp)
};
const char* to_string(Formulation f);

struct OcpConfig {
  int horizon = 15;         // N
  double step_s = 0.01;     // [s] T / N
  int rk4_substeps = 5;     // RK4 steps per shooting interval (docs/nmpc.md: 1 is off by degrees
                            // at the gust peak)
  double Q_u = 0.01;        // weight of u~^2
  double slack_l1 = 1.0e3;  // [1/rad] exact-penalty weight, linear
  double slack_l2 = 1.0e4;  // [1/rad^2] quadratic penalty weight
  TighteningParams tightening;
  // RK4 substeps of the shooting map whose curvature the exact Hessian uses; 0: automatic, 2
  // for single shooting, rk4_substeps for multiple shooting (docs/nmpc.md, measured). Fewer
  // make the Hessian cheaper and approximate; first derivatives and constraints keep
  // rk4_substeps.
  int hessian_substeps = 0;
  Formulation formulation = Formulation::kSingleShooting;  // the benchmark's choice
  // The disturbance the prediction carries (kNone: the nominal model).
  DisturbanceConfig disturbance;
};

class Ocp {
 public:
  static constexpr int kStage = model::kNx + 1;  // x~_i and u~_i
  using StageJacobian = Eigen::Matrix<double, model::kNx, kStage>;
  using StageHessian = Eigen::Matrix<double, kStage, kStage>;
  // Scaling (docs/nmpc.md, "Formulations"): W_x [m, rad, m/s, rad/s, rad] and W_u [rad].
  static constexpr std::array<double, model::kNx> kWx = {0.0279, 0.4894, 0.4952, 6.8143, 0.3491};
  static constexpr double kWu = 0.3491;
  static constexpr std::array<double, model::kNx> kQx = {1.0, 10.0, 0.0, 0.0, 0.0};
  static constexpr std::array<double, model::kNx> kQN = {15.0, 150.0, 0.0, 0.0, 0.0};

  Ocp(const model::Params& p, const OcpConfig& c);

  const OcpConfig& config() const { return c_; }
  const model::WingModel& model() const { return model_; }
  // The prediction model from here on (the online model correction, docs/indi.md); the
  // problem's structure and scaling stay.
  void set_model(const model::Params& p) { model_ = model::WingModel(p); }
  int horizon() const { return N_; }
  int n() const { return n_; }
  int m() const { return m_; }
  int nnz_jacobian() const { return nnz_jac_; }
  int nnz_hessian(HessianMode mode) const;

  // Variable indices.
  int ix(int i) const { return kStage * i; }                        // x~_i, i = 0..N
  int iu(int i) const { return kStage * i + model::kNx; }           // u~_i, i = 0..N-1
  int is(int i) const { return kStage * N_ + model::kNx + i - 1; }  // s_i, i = 1..N

  // The measured state, the residue bound and the disturbance estimate of this solve. False if
  // any is not finite.
  bool set_problem(const model::State& x0, double wbar, const DisturbanceInput& d = {});
  const model::State& x0() const { return x0_; }
  const TightenedBounds& bounds() const { return bounds_; }

  // Ipopt's derivative checker does not perturb fixed variables: it checks with x~_0 free.
  void set_fixed_initial_state(bool fixed) { fix_x0_ = fixed; }
  void variable_bounds(double* zl, double* zu) const;
  void constraint_bounds(double* gl, double* gu) const;

  // z changed: the next evaluation recomputes the shooting maps and their Jacobians.
  void invalidate() { cached_ = false; }
  double objective(const double* z) const;
  void objective_gradient(const double* z, double* grad) const;
  void constraints(const double* z, double* g);
  void jacobian_structure(int* irow, int* jcol) const;
  void jacobian(const double* z, double* values);
  void hessian_structure(HessianMode mode, int* irow, int* jcol) const;
  // Lower triangle of obj_factor * cost Hessian + sum lambda_k * constraint Hessian k.
  void hessian(HessianMode mode, const double* z, double obj_factor, const double* lambda,
               double* values) const;

  // Interval i's shooting map in SI units and its Jacobians (A = dF/dx, B = dF/du; may be
  // null), with rk4_substeps or `substeps` RK4 steps.
  void shoot(int i, const model::State& x, double u, model::State* xn, model::StateJacobian* A,
             model::InputJacobian* B) const {
    shoot_n(i, c_.rk4_substeps, x, u, xn, A, B);
  }
  void shoot_n(int i, int substeps, const model::State& x, double u, model::State* xn,
               model::StateJacobian* A, model::InputJacobian* B) const;

  // Cold initial guess: u = 0 and the states simulated from x0, slack = the violation.
  void initial_guess(double* z) const;

  // Largest |shooting defect| of z in scaled units.
  double max_defect(const double* z) const;

  // Interval i's scaled shooting map at zs = (x~, u~): c = F(x, u) ./ W_x and its scaled 5x6
  // Jacobian (J may be null).
  void stage(int i, const double* zs, model::State* c, StageJacobian* J, int substeps = 0) const;
  // Hessian of lam' F~_i at zs in (x~, u~), symmetrised: forward differences of the analytic
  // gradient J' lam, J0 the Jacobian at zs.
  void stage_curvature(int i, const double* zs, const StageJacobian& J0, const double* lam,
                       StageHessian* H) const;

  // Unscaling helpers.
  model::State state(const double* z, int i) const;
  double input(const double* z, int i) const { return kWu * z[iu(i)]; }

 private:
  void ensure(const double* z);
  // Interval i's RK4 steps' forcing with `substeps` steps, nullptr without a disturbance law.
  const model::StepForcing* forcing(int i, int substeps) const;

  model::WingModel model_;
  OcpConfig c_;
  int N_, n_, m_, nnz_jac_;
  double beta_max_;  // [rad]
  model::State x0_ = model::State::Zero();
  TightenedBounds bounds_;
  bool fix_x0_ = true;
  bool cached_ = false;
  std::vector<model::State> F_;  // scaled F(x_i, u_i) ./ W_x, per stage
  std::vector<Eigen::Matrix<double, model::kNx, kStage>> J_;  // its Jacobian in scaled variables
  std::vector<double> zc_;        // the point F_ and J_ were computed at
  DisturbanceInput disturbance_;  // this solve's estimate
  bool forced_ = false;           // a disturbance law is on
  // The forcing of every RK4 step over the horizon with rk4_substeps and with hessian_substeps
  // per interval (horizon_forcing), recomputed by set_problem.
  std::vector<model::StepForcing> forcing_, forcing_h_;
  mutable std::vector<model::StepForcing> forcing_other_;  // any other substep count (tests)
};

}  // namespace gustguard::nmpc
