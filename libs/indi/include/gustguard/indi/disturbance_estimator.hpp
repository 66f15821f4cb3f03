#pragma once
// The additive disturbance INDI sees (paper eq. 11, docs/indi.md): what the filtered
// accelerations hold beyond the nominal model's, on the h'' and alpha'' rows,
//   w = x_f'[hdot, alphadot] - f(x_f) - g u_f,   u_f = beta_f,
// with f and g the input-affine split of the nominal wing model (docs/model.md, "Input-affine
// form"). The filter makes this hold for disturbances slow against its cutoff: w is the filtered
// disturbance, delayed by the filter's lag.
#include <Eigen/Dense>

#include "gustguard/model/types.hpp"
#include "gustguard/model/wing_model.hpp"

namespace gustguard::indi {

class DisturbanceEstimator {
 public:
  explicit DisturbanceEstimator(const model::Params& p) : model_(p) {}

  // w = [w_h [m/s^2], w_alpha [rad/s^2]] from the filtered state x_f and its derivative x_f'.
  Eigen::Vector2d estimate(const model::State& x_f, const model::State& xdot_f) const;

  const model::WingModel& model() const { return model_; }
  const Eigen::Vector2d& g() const { return model_.g_accel(); }  // [m/s^2/rad, 1/s^2]

 private:
  model::WingModel model_;
};

}  // namespace gustguard::indi
