#include "gustguard/indi/disturbance_estimator.hpp"

namespace gustguard::indi {

Eigen::Vector2d DisturbanceEstimator::estimate(const model::State& x_f,
                                               const model::State& xdot_f) const {
  // x_f'[hdot], x_f'[alphadot] are the filtered accelerations [m/s^2, rad/s^2].
  const Eigen::Vector2d acc(xdot_f[model::kHdot], xdot_f[model::kAlphadot]);
  return acc - model_.f_accel(x_f) - model_.g_accel() * x_f[model::kBeta];
}

}  // namespace gustguard::indi
