#include "gustguard/nmpc/condensed_ocp.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::nmpc {

using model::kAlpha;
using model::kNx;
using model::State;

namespace {
constexpr double kInf = 1.0e20;  // beyond Ipopt's nlp_upper_bound_inf (1e19): no bound
}  // namespace

CondensedOcp::CondensedOcp(const model::Params& p, const OcpConfig& c)
    : ms_(p, c),
      N_(ms_.horizon()),
      wc_(2 * N_),
      X_(N_ + 1),
      zs_(Ocp::kStage * N_),
      J_(N_),
      S_(N_ + 1, Sens::Zero(kNx, N_)),
      lam_(N_),
      H_(N_, N_),
      Z_(Ocp::kStage, N_),
      HZ_(Ocp::kStage, N_) {}

int CondensedOcp::nnz_hessian(HessianMode mode) const {
  return mode == HessianMode::kQuasiNewton ? 0 : N_ * (N_ + 1) / 2 + N_;
}

void CondensedOcp::variable_bounds(double* wl, double* wu) const {
  const double b = ms_.model().params().beta_max / Ocp::kWu;
  for (int i = 0; i < N_; ++i) {
    wl[iu(i)] = -b;
    wu[iu(i)] = b;
  }
  for (int i = 1; i <= N_; ++i) {
    wl[is(i)] = 0.0;
    wu[is(i)] = kInf;
  }
}

void CondensedOcp::constraint_bounds(double* gl, double* gu) const {
  const TightenedBounds& b = ms_.bounds();
  for (int i = 1; i <= N_; ++i) {
    const int r = 2 * (i - 1);
    gl[r] = -kInf;
    gu[r] = b.hi(i);
    gl[r + 1] = b.lo(i);
    gu[r + 1] = kInf;
  }
}

void CondensedOcp::ensure(const double* w, bool jac) {
  const bool same = (have_states_ || have_jac_) && std::equal(w, w + n(), wc_.begin());
  if (same && (have_jac_ || !jac)) return;
  if (!same) have_states_ = have_jac_ = false;
  const auto& W = Ocp::kWx;
  X_[0] = ms_.x0();
  for (int i = 0; i < N_; ++i) {
    double* zs = zs_.data() + Ocp::kStage * i;
    for (int j = 0; j < kNx; ++j) zs[j] = X_[i][j] / W[j];
    zs[kNx] = w[iu(i)];
    if (!jac) {
      ms_.shoot(i, X_[i], Ocp::kWu * w[iu(i)], &X_[i + 1], nullptr, nullptr);
      continue;
    }
    // The same call as without Jacobians, so that both give the same states.
    model::StateJacobian A;
    model::InputJacobian B;
    ms_.shoot(i, X_[i], Ocp::kWu * w[iu(i)], &X_[i + 1], &A, &B);
    for (int r = 0; r < kNx; ++r) {
      for (int j = 0; j < kNx; ++j) J_[i](r, j) = A(r, j) * W[j] / W[r];
      J_[i](r, kNx) = B[r] * Ocp::kWu / W[r];
    }
    // S_{i+1} = A~_i S_i + B~_i e_i'.
    S_[i + 1].noalias() = J_[i].leftCols<kNx>() * S_[i];
    S_[i + 1].col(i) += J_[i].col(kNx);
  }
  std::copy(w, w + n(), wc_.begin());
  have_states_ = true;
  have_jac_ = jac;
}

const State& CondensedOcp::state(const double* w, int i) {
  ensure(w, false);
  return X_[i];
}

double CondensedOcp::objective(const double* w) {
  ensure(w, false);
  const OcpConfig& c = ms_.config();
  const auto& W = Ocp::kWx;
  double f = 0.0;
  for (int i = 0; i <= N_; ++i) {
    const auto& Q = i < N_ ? Ocp::kQx : Ocp::kQN;
    for (int j = 0; j < 2; ++j) f += Q[j] * (X_[i][j] / W[j]) * (X_[i][j] / W[j]);
  }
  for (int i = 0; i < N_; ++i) f += c.Q_u * w[iu(i)] * w[iu(i)];
  for (int i = 1; i <= N_; ++i) f += c.slack_l1 * w[is(i)] + c.slack_l2 * w[is(i)] * w[is(i)];
  return f;
}

void CondensedOcp::objective_gradient(const double* w, double* g) {
  ensure(w, true);
  const OcpConfig& c = ms_.config();
  Eigen::Map<Eigen::VectorXd> gu(g, N_);
  for (int i = 0; i < N_; ++i) gu[i] = 2.0 * c.Q_u * w[iu(i)];
  for (int i = 1; i <= N_; ++i) {
    const auto& Q = i < N_ ? Ocp::kQx : Ocp::kQN;
    for (int j = 0; j < 2; ++j) {
      gu += (2.0 * Q[j] * X_[i][j] / Ocp::kWx[j]) * S_[i].row(j).transpose();
    }
  }
  for (int i = 1; i <= N_; ++i) g[is(i)] = c.slack_l1 + 2.0 * c.slack_l2 * w[is(i)];
}

void CondensedOcp::constraints(const double* w, double* g) {
  ensure(w, false);
  for (int i = 1; i <= N_; ++i) {
    const double a = X_[i][kAlpha];
    g[2 * (i - 1)] = a - w[is(i)];
    g[2 * (i - 1) + 1] = a + w[is(i)];
  }
}

void CondensedOcp::jacobian_structure(int* irow, int* jcol) const {
  int k = 0;
  for (int i = 1; i <= N_; ++i) {
    for (int q = 0; q < 2; ++q) {
      const int r = 2 * (i - 1) + q;
      for (int j = 0; j < i; ++j, ++k) {
        irow[k] = r;
        jcol[k] = iu(j);
      }
      irow[k] = r;
      jcol[k++] = is(i);
    }
  }
}

void CondensedOcp::jacobian(const double* w, double* v) {
  ensure(w, true);
  const double wa = Ocp::kWx[kAlpha];
  int k = 0;
  for (int i = 1; i <= N_; ++i) {
    for (int q = 0; q < 2; ++q) {
      for (int j = 0; j < i; ++j) v[k++] = wa * S_[i](kAlpha, j);
      v[k++] = q == 0 ? -1.0 : 1.0;
    }
  }
}

void CondensedOcp::hessian_structure(HessianMode mode, int* irow, int* jcol) const {
  if (mode == HessianMode::kQuasiNewton) return;
  int k = 0;
  for (int a = 0; a < N_; ++a) {
    for (int b = 0; b <= a; ++b, ++k) {
      irow[k] = iu(a);
      jcol[k] = iu(b);
    }
  }
  for (int i = 1; i <= N_; ++i, ++k) irow[k] = jcol[k] = is(i);
}

void CondensedOcp::hessian(HessianMode mode, const double* w, double sigma, const double* lambda,
                           double* v) {
  if (mode == HessianMode::kQuasiNewton) return;
  ensure(w, true);
  const OcpConfig& c = ms_.config();
  const auto& W = Ocp::kWx;
  const bool exact = mode == HessianMode::kExact;
  if (exact) {
    // Adjoint sweep: the defect multipliers that make the multiple-shooting Lagrangian
    // stationary in x~_1 .. x~_N (its pitch rows enter at alpha, lambda of rows 2(i-1), 2i-1).
    const double wa = W[kAlpha];
    State l = State::Zero();
    for (int i = N_; i >= 1; --i) {
      const auto& Q = i < N_ ? Ocp::kQx : Ocp::kQN;
      State r = State::Zero();
      for (int j = 0; j < 2; ++j) r[j] = sigma * 2.0 * Q[j] * X_[i][j] / W[j];
      r[kAlpha] += wa * (lambda[2 * (i - 1)] + lambda[2 * (i - 1) + 1]);
      if (i < N_) r += J_[i].leftCols<kNx>().transpose() * l;
      l = r;
      lam_[i - 1] = l;
    }
  }
  // H = sum_i Z_i' H_i Z_i, Z_i = [S_i; e_i'], H_i the stage Hessian (cost + lam_i' F~_i).
  H_.setZero();
  for (int i = 0; i < N_; ++i) {
    Ocp::StageHessian Hi = Ocp::StageHessian::Zero();
    if (exact) ms_.stage_curvature(i, zs_.data() + Ocp::kStage * i, J_[i], lam_[i].data(), &Hi);
    for (int j = 0; j < 2; ++j) Hi(j, j) += sigma * 2.0 * Ocp::kQx[j];
    Hi(kNx, kNx) += sigma * 2.0 * c.Q_u;
    const int cols = i + 1;  // Z_i is zero beyond column i
    Z_.topLeftCorner(kNx, cols) = S_[i].leftCols(cols);
    Z_.row(kNx).head(cols).setZero();
    Z_(kNx, i) = 1.0;
    HZ_.leftCols(cols).noalias() = Hi * Z_.leftCols(cols);
    H_.topLeftCorner(cols, cols).noalias() += Z_.leftCols(cols).transpose() * HZ_.leftCols(cols);
  }
  for (int j = 0; j < 2; ++j) {
    H_.noalias() += (sigma * 2.0 * Ocp::kQN[j]) * S_[N_].row(j).transpose() * S_[N_].row(j);
  }
  int k = 0;
  for (int a = 0; a < N_; ++a) {
    for (int b = 0; b <= a; ++b) v[k++] = H_(a, b);
  }
  for (int i = 1; i <= N_; ++i) v[k++] = sigma * 2.0 * c.slack_l2;
}

void CondensedOcp::slacks_from_violation(double* w) {
  for (int i = 1; i <= N_; ++i) w[is(i)] = 0.0;
  ensure(w, false);
  const TightenedBounds& b = ms_.bounds();
  for (int i = 1; i <= N_; ++i) {
    const double a = X_[i][kAlpha];
    w[is(i)] = std::max({0.0, a - b.hi(i), b.lo(i) - a});
  }
  invalidate();
}

void CondensedOcp::initial_guess(double* w) {
  std::fill(w, w + n(), 0.0);
  slacks_from_violation(w);
}

}  // namespace gustguard::nmpc
