#include "gustguard/indi/model_correction.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::indi {
namespace {

model::Params doubled_spring(model::Params p) {
  p.k_a[0] *= 2.0;
  return p;
}

// Initial covariance: errors of order one are plausible before any data.
constexpr double kP0 = 1.0;

}  // namespace

ModelCorrection::ModelCorrection(const model::Params& p, double period_s, double memory_s)
    : p_(p),
      model_(p),
      doubled_(doubled_spring(p)),
      lambda_(std::exp(-period_s / memory_s)),
      P_(kP0 * Eigen::Matrix2d::Identity()),
      p_max_(2.0 * kP0) {
  const Eigen::Vector2d& g = model_.g_accel();
  scale_ = {1.0 / (std::fabs(g[0]) * p.beta_max), 1.0 / (std::fabs(g[1]) * p.beta_max)};
}

Eigen::Matrix2d ModelCorrection::regressors(const model::State& x) const {
  Eigen::Matrix2d R;
  model::State xs = x;
  R.col(0) = doubled_.f_accel(xs) - model_.f_accel(xs);
  R.col(1) = model_.g_accel() * x[model::kBeta];
  return R;
}

void ModelCorrection::update(const model::State& x, const Eigen::Vector2d& w) {
  if (!x.allFinite() || !w.allFinite()) return;
  const Eigen::Matrix2d R = regressors(x);
  for (int r = 0; r < 2; ++r) {
    const Eigen::Vector2d phi = scale_[r] * R.row(r).transpose();
    const double y = scale_[r] * w[r];
    const Eigen::Vector2d Pphi = P_ * phi;
    const double den = lambda_ + phi.dot(Pphi);
    const Eigen::Vector2d K = Pphi / den;
    theta_ += K * (y - phi.dot(theta_));
    P_ -= K * Pphi.transpose();
    // Forget only while P is bounded: without excitation (the wing at rest) P would grow
    // without bound and the next sample would throw the estimate anywhere.
    if (P_.trace() < p_max_) P_ /= lambda_;
    P_ = 0.5 * (P_ + P_.transpose());
  }
  theta_[0] = std::clamp(theta_[0], kStiffnessRange[0], kStiffnessRange[1]);
  theta_[1] = std::clamp(theta_[1], kEffectivenessRange[0], kEffectivenessRange[1]);
  ++updates_;
}

Eigen::Vector2d ModelCorrection::explained(const model::State& x) const {
  return regressors(x) * theta_;
}

model::Params ModelCorrection::corrected() const {
  model::Params p = p_;
  p.k_a[0] *= 1.0 + theta_[0];
  p.c_lb *= 1.0 + theta_[1];
  p.c_mb *= 1.0 + theta_[1];
  return p;
}

}  // namespace gustguard::indi
