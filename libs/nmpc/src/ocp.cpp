#include "gustguard/nmpc/ocp.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "gustguard/model/rk4.hpp"

namespace gustguard::nmpc {

using model::kNx;
using model::State;
using Stage = Eigen::Matrix<double, kNx, 1 + kNx>;

namespace {
constexpr double kInf = 1.0e20;  // beyond Ipopt's nlp_upper_bound_inf (1e19): no bound
// Forward-difference step for the exact Hessian [scaled units; the variables are O(0.01..1)]:
// truncation O(h F''') and cancellation O(eps / h) errors are both ~1e-8 relative.
constexpr double kFdStep = 1.0e-8;
}  // namespace

const char* to_string(HessianMode m) {
  // By the enum's value.
  static constexpr const char* kNames[] = {"exact", "gauss_newton", "quasi_newton"};
  const auto i = static_cast<size_t>(m);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

const char* to_string(Formulation f) {
  return f == Formulation::kSingleShooting ? "single_shooting" : "multiple_shooting";
}

Ocp::Ocp(const model::Params& p, const OcpConfig& c)
    : model_(p),
      c_(c),
      N_(std::clamp(c.horizon, 1, kMaxHorizon)),
      n_(kStage * N_ + kNx + N_),
      m_(kNx * N_ + 2 * N_),
      nnz_jac_(N_ * (kNx * kStage + kNx) + 4 * N_),
      beta_max_(p.beta_max),
      bounds_(c.tightening, N_, c.step_s),
      F_(N_),
      J_(N_),
      zc_(n_) {
  c_.horizon = N_;
  c_.rk4_substeps = std::max(1, c.rk4_substeps);
  if (c_.hessian_substeps <= 0) {
    const bool single = c_.formulation == Formulation::kSingleShooting;
    c_.hessian_substeps = single ? std::min(2, c_.rk4_substeps) : c_.rk4_substeps;
  }
}

int Ocp::nnz_hessian(HessianMode mode) const {
  switch (mode) {
    case HessianMode::kExact:
      return N_ * (kStage * (kStage + 1) / 2) + kNx + N_;
    case HessianMode::kGaussNewton:
      return N_ * kStage + kNx + N_;
    case HessianMode::kQuasiNewton:
      return 0;
  }
  return 0;
}

bool Ocp::set_problem(const State& x0, double wbar, const DisturbanceInput& d) {
  if (!x0.allFinite() || !std::isfinite(wbar) || !d.w.allFinite() || !std::isfinite(d.t_s)) {
    return false;
  }
  x0_ = x0;
  bounds_.update(wbar);
  disturbance_ = d;
  forced_ = horizon_forcing(c_.disturbance, d, N_, c_.step_s, c_.rk4_substeps, &forcing_);
  horizon_forcing(c_.disturbance, d, N_, c_.step_s, c_.hessian_substeps, &forcing_h_);
  cached_ = false;
  return true;
}

const model::StepForcing* Ocp::forcing(int i, int ns) const {
  if (!forced_) return nullptr;
  if (ns == c_.rk4_substeps) return forcing_.data() + i * ns;
  if (ns == c_.hessian_substeps) return forcing_h_.data() + i * ns;
  horizon_forcing(c_.disturbance, disturbance_, N_, c_.step_s, ns, &forcing_other_);
  return forcing_other_.data() + i * ns;
}

void Ocp::variable_bounds(double* zl, double* zu) const {
  std::fill(zl, zl + n_, -kInf);
  std::fill(zu, zu + n_, kInf);
  // x~_0 is the measurement: fixed variables, which Ipopt removes from the problem.
  if (fix_x0_) {
    for (int j = 0; j < kNx; ++j) zl[ix(0) + j] = zu[ix(0) + j] = x0_[j] / kWx[j];
  }
  for (int i = 0; i < N_; ++i) {
    zl[iu(i)] = -beta_max_ / kWu;
    zu[iu(i)] = beta_max_ / kWu;
  }
  for (int i = 1; i <= N_; ++i) {
    zl[ix(i) + model::kBeta] = -beta_max_ / kWx[model::kBeta];
    zu[ix(i) + model::kBeta] = beta_max_ / kWx[model::kBeta];
    zl[is(i)] = 0.0;
  }
}

void Ocp::constraint_bounds(double* gl, double* gu) const {
  std::fill(gl, gl + kNx * N_, 0.0);
  std::fill(gu, gu + kNx * N_, 0.0);
  for (int i = 1; i <= N_; ++i) {
    const int r = kNx * N_ + 2 * (i - 1);
    gl[r] = -kInf;
    gu[r] = bounds_.hi(i);
    gl[r + 1] = bounds_.lo(i);
    gu[r + 1] = kInf;
  }
}

void Ocp::shoot_n(int i, int ns, const State& x, double u, State* xn, model::StateJacobian* A,
                  model::InputJacobian* B) const {
  *xn = model::rk4_steps(model_, x, u, c_.step_s / ns, ns, forcing(i, ns), A, B);
}

void Ocp::stage(int i, const double* zs, State* c, Stage* J, int substeps) const {
  const int ns = substeps > 0 ? substeps : c_.rk4_substeps;
  State x;
  for (int j = 0; j < kNx; ++j) x[j] = kWx[j] * zs[j];
  const double u = kWu * zs[kNx];
  State xn;
  if (J == nullptr) {
    shoot_n(i, ns, x, u, &xn, nullptr, nullptr);
  } else {
    model::StateJacobian A;
    model::InputJacobian B;
    shoot_n(i, ns, x, u, &xn, &A, &B);
    for (int r = 0; r < kNx; ++r) {
      for (int j = 0; j < kNx; ++j) (*J)(r, j) = A(r, j) * kWx[j] / kWx[r];
      (*J)(r, kNx) = B[r] * kWu / kWx[r];
    }
  }
  for (int r = 0; r < kNx; ++r) (*c)[r] = xn[r] / kWx[r];
}

void Ocp::ensure(const double* z) {
  // Ipopt's new_x flag is not enough: its derivative checker evaluates perturbed points without
  // it. Comparing the point costs 110 doubles.
  if (cached_ && std::equal(z, z + n_, zc_.begin())) return;
  for (int i = 0; i < N_; ++i) stage(i, z + ix(i), &F_[i], &J_[i]);
  std::copy(z, z + n_, zc_.begin());
  cached_ = true;
}

double Ocp::objective(const double* z) const {
  double f = 0.0;
  for (int i = 0; i < N_; ++i) {
    for (int j = 0; j < 2; ++j) f += kQx[j] * z[ix(i) + j] * z[ix(i) + j];
    f += c_.Q_u * z[iu(i)] * z[iu(i)];
  }
  for (int j = 0; j < 2; ++j) f += kQN[j] * z[ix(N_) + j] * z[ix(N_) + j];
  for (int i = 1; i <= N_; ++i) f += c_.slack_l1 * z[is(i)] + c_.slack_l2 * z[is(i)] * z[is(i)];
  return f;  // Q_x, Q_N are zero beyond h and alpha
}

void Ocp::objective_gradient(const double* z, double* g) const {
  std::fill(g, g + n_, 0.0);
  for (int i = 0; i < N_; ++i) {
    for (int j = 0; j < kNx; ++j) g[ix(i) + j] = 2.0 * kQx[j] * z[ix(i) + j];
    g[iu(i)] = 2.0 * c_.Q_u * z[iu(i)];
  }
  for (int j = 0; j < kNx; ++j) g[ix(N_) + j] = 2.0 * kQN[j] * z[ix(N_) + j];
  for (int i = 1; i <= N_; ++i) g[is(i)] = c_.slack_l1 + 2.0 * c_.slack_l2 * z[is(i)];
}

void Ocp::constraints(const double* z, double* g) {
  ensure(z);
  for (int i = 0; i < N_; ++i) {
    for (int r = 0; r < kNx; ++r) g[kNx * i + r] = F_[i][r] - z[ix(i + 1) + r];
  }
  const double wa = kWx[model::kAlpha];
  for (int i = 1; i <= N_; ++i) {
    const int r = kNx * N_ + 2 * (i - 1);
    const double a = wa * z[ix(i) + model::kAlpha];
    g[r] = a - z[is(i)];
    g[r + 1] = a + z[is(i)];
  }
}

void Ocp::jacobian_structure(int* irow, int* jcol) const {
  int k = 0;
  for (int i = 0; i < N_; ++i) {
    for (int r = 0; r < kNx; ++r) {
      for (int j = 0; j < kStage; ++j, ++k) {
        irow[k] = kNx * i + r;
        jcol[k] = ix(i) + j;
      }
      irow[k] = kNx * i + r;
      jcol[k] = ix(i + 1) + r;
      ++k;
    }
  }
  for (int i = 1; i <= N_; ++i) {
    const int r = kNx * N_ + 2 * (i - 1);
    for (int q = 0; q < 2; ++q) {
      irow[k] = r + q;
      jcol[k++] = ix(i) + model::kAlpha;
      irow[k] = r + q;
      jcol[k++] = is(i);
    }
  }
}

void Ocp::jacobian(const double* z, double* v) {
  ensure(z);
  int k = 0;
  for (int i = 0; i < N_; ++i) {
    for (int r = 0; r < kNx; ++r) {
      for (int j = 0; j < kStage; ++j) v[k++] = J_[i](r, j);
      v[k++] = -1.0;
    }
  }
  const double wa = kWx[model::kAlpha];
  for (int i = 1; i <= N_; ++i) {
    v[k++] = wa;
    v[k++] = -1.0;
    v[k++] = wa;
    v[k++] = 1.0;
  }
}

void Ocp::hessian_structure(HessianMode mode, int* irow, int* jcol) const {
  int k = 0;
  for (int i = 0; i < N_; ++i) {
    if (mode == HessianMode::kExact) {
      for (int a = 0; a < kStage; ++a) {
        for (int b = 0; b <= a; ++b, ++k) {
          irow[k] = ix(i) + a;
          jcol[k] = ix(i) + b;
        }
      }
    } else if (mode == HessianMode::kGaussNewton) {
      for (int a = 0; a < kStage; ++a, ++k) irow[k] = jcol[k] = ix(i) + a;
    }
  }
  if (mode == HessianMode::kQuasiNewton) return;
  for (int j = 0; j < kNx; ++j, ++k) irow[k] = jcol[k] = ix(N_) + j;
  for (int i = 1; i <= N_; ++i, ++k) irow[k] = jcol[k] = is(i);
}

void Ocp::hessian(HessianMode mode, const double* z, double sigma, const double* lambda,
                  double* v) const {
  if (mode == HessianMode::kQuasiNewton) return;
  int k = 0;
  for (int i = 0; i < N_; ++i) {
    Eigen::Matrix<double, kStage, 1> cost;
    for (int j = 0; j < kNx; ++j) cost[j] = 2.0 * kQx[j];
    cost[kNx] = 2.0 * c_.Q_u;
    if (mode == HessianMode::kGaussNewton) {
      for (int a = 0; a < kStage; ++a) v[k++] = sigma * cost[a];
      continue;
    }
    // Exact: the Hessian of lambda_i' F~_i from the Jacobian at z (cached by the Jacobian
    // evaluation Ipopt makes at the same point).
    StageJacobian J0;
    if (cached_ && std::equal(z, z + n_, zc_.begin())) {
      J0 = J_[i];
    } else {
      State c;
      stage(i, z + ix(i), &c, &J0);
    }
    StageHessian H;
    stage_curvature(i, z + ix(i), J0, lambda + kNx * i, &H);
    for (int a = 0; a < kStage; ++a) {
      for (int b = 0; b <= a; ++b) {
        v[k++] = H(a, b) + (a == b ? sigma * cost[a] : 0.0);
      }
    }
  }
  for (int j = 0; j < kNx; ++j) v[k++] = sigma * 2.0 * kQN[j];
  for (int i = 1; i <= N_; ++i) v[k++] = sigma * 2.0 * c_.slack_l2;
}

void Ocp::stage_curvature(int i, const double* z, const StageJacobian& J0, const double* lambda,
                          StageHessian* H) const {
  // The derivative of the analytic gradient J' lambda by forward differences in each of the
  // stage's six scaled variables.
  // With hessian_substeps the base Jacobian is recomputed with the same (fewer) substeps.
  Eigen::Map<const State> lam(lambda);
  double zs[kStage];
  std::copy(z, z + kStage, zs);
  const int hs = c_.hessian_substeps;
  State c;
  StageJacobian Jh;
  if (hs != c_.rk4_substeps) stage(i, zs, &c, &Jh, hs);
  const StageJacobian& Jb = hs != c_.rk4_substeps ? Jh : J0;
  const Eigen::Matrix<double, kStage, 1> g0 = Jb.transpose() * lam;
  for (int d = 0; d < kStage; ++d) {
    StageJacobian Jp;
    const double z0 = zs[d];
    zs[d] = z0 + kFdStep;
    stage(i, zs, &c, &Jp, hs);
    zs[d] = z0;
    H->col(d) = (Jp.transpose() * lam - g0) / kFdStep;
  }
  *H = 0.5 * (*H + H->transpose()).eval();
}

State Ocp::state(const double* z, int i) const {
  State x;
  for (int j = 0; j < kNx; ++j) x[j] = kWx[j] * z[ix(i) + j];
  return x;
}

void Ocp::initial_guess(double* z) const {
  std::fill(z, z + n_, 0.0);
  State x = x0_;
  for (int i = 0; i <= N_; ++i) {
    for (int j = 0; j < kNx; ++j) z[ix(i) + j] = x[j] / kWx[j];
    if (i >= 1) {
      const double a = x[model::kAlpha];
      z[is(i)] = std::max({0.0, a - bounds_.hi(i), bounds_.lo(i) - a});
    }
    if (i < N_) {
      State xn;
      shoot(i, x, 0.0, &xn, nullptr, nullptr);
      x = xn;
    }
  }
}

double Ocp::max_defect(const double* z) const {
  double d = 0.0;
  for (int i = 0; i < N_; ++i) {
    State c;
    stage(i, z + ix(i), &c, nullptr);
    for (int r = 0; r < kNx; ++r) d = std::max(d, std::fabs(c[r] - z[ix(i + 1) + r]));
  }
  return d;
}

}  // namespace gustguard::nmpc
