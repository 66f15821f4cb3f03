#include "gustguard/scheme/degraded_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "gustguard/model/wing_model.hpp"

namespace gustguard::scheme {

namespace {
// nmpc::Ocp's scaling (docs/nmpc.md, "Formulations"): x~ = x ./ W_x, u~ = u / W_u.
constexpr double kWx[model::kNx] = {0.0279, 0.4894, 0.4952, 6.8143, 0.3491};
constexpr double kWu = 0.3491;
constexpr double kQx[model::kNx] = {1.0, 10.0, 0.0, 0.0, 0.0};
}  // namespace

DegradedLaw::Weights DegradedLaw::nmpc_weights(double Q_u) {
  Weights w;
  for (int i = 0; i < model::kNx; ++i) w.q[i] = kQx[i] / (kWx[i] * kWx[i]);
  w.r = Q_u / (kWu * kWu);
  return w;
}

DegradedLaw::DegradedLaw(const model::Params& p, double period_s, const Weights& w)
    : beta_max_(p.beta_max), actuator_step_(1.0 - std::exp(-p.w_c * period_s)) {
  const model::WingModel m(p);
  model::StateJacobian A;
  model::InputJacobian B;
  m.derivative(model::State::Zero(), 0.0, 0.0, &A, &B);
  // Zero-order-hold sampling: exp([[A B] [0 0]] T) = [[A_d B_d] [0 1]].
  constexpr int n = model::kNx;
  Eigen::Matrix<double, n + 1, n + 1> M = Eigen::Matrix<double, n + 1, n + 1>::Zero();
  M.topLeftCorner<n, n>() = A * period_s;
  M.topRightCorner<n, 1>() = B * period_s;
  const Eigen::Matrix<double, n + 1, n + 1> E = M.exp();
  const model::StateJacobian Ad = E.topLeftCorner<n, n>();
  const model::InputJacobian Bd = E.topRightCorner<n, 1>();
  // The discrete algebraic Riccati equation by fixed-point iteration (converges from Q: the
  // pair is stabilisable, the open loop is stable).
  const model::StateJacobian Q = w.q.asDiagonal();
  model::StateJacobian P = Q;
  for (int it = 0; it < 100000; ++it) {
    const double s = w.r + (Bd.transpose() * P * Bd)(0, 0);
    const Eigen::Matrix<double, 1, n> K = (Bd.transpose() * P * Ad) / s;
    const model::StateJacobian Pn = Q + Ad.transpose() * P * (Ad - Bd * K);
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = 0.5 * (Pn + Pn.transpose());
    K_ = K;
    if (change <= 1e-12 * std::max(1.0, P.cwiseAbs().maxCoeff())) break;
  }
  if (!K_.allFinite()) throw std::runtime_error("degraded law: the Riccati iteration diverged");
  radius_ = (Ad - Bd * K_).eigenvalues().cwiseAbs().maxCoeff();
}

double DegradedLaw::u0(const model::State& x) const {
  const double u = -(K_ * x)(0, 0);
  return std::isfinite(u) ? std::clamp(u, -beta_max_, beta_max_) : 0.0;
}

}  // namespace gustguard::scheme
