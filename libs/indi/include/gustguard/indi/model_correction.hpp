#pragma once
// The plant's error against the controllers' model, estimated online from INDI's disturbance
// estimate (docs/indi.md, "Model correction"). INDI's estimate w holds everything the model
// misses: the gust, and a plant that is not its model. Two errors shape the wing's response and
// defeat the schemes when they are large (docs/results.md, "Robustness to model error"): a pitch
// spring softer or stiffer than modelled and a flap more or less effective. Both enter w
// linearly:
//   w ~= a phi_k(x) + b g beta,  phi_k(x) = the model's pitch-spring acceleration at x,
// with a = k_a0_plant / k_a0_model - 1 and b = c_plant / c_model - 1 (c_mb and c_lb together).
// Recursive least squares with exponential forgetting (memory_s) estimates (a, b) once per
// control tick; the corrected model has k_a0 (1 + a) and c_mb, c_lb (1 + b). Allocates nothing
// per update.
#include <Eigen/Dense>

#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/model/wing_model.hpp"

namespace gustguard::indi {

class ModelCorrection {
 public:
  // `period_s`: the update period [s]; `memory_s`: the forgetting time constant [s].
  ModelCorrection(const model::Params& p, double period_s, double memory_s);

  // One tick: the state x (measured; beta its flap deflection) and INDI's estimate w
  // [m/s^2, rad/s^2] at it.
  void update(const model::State& x, const Eigen::Vector2d& w);

  double stiffness_error() const { return theta_[0]; }      // a [-]
  double effectiveness_error() const { return theta_[1]; }  // b [-]
  // The part of w the estimated errors explain at x.
  Eigen::Vector2d explained(const model::State& x) const;
  // The model with the estimated errors: k_a[0] (1 + a), c_lb and c_mb (1 + b).
  model::Params corrected() const;
  // The corrected flap acceleration per rad, g (1 + b).
  Eigen::Vector2d g() const { return (1.0 + theta_[1]) * model_.g_accel(); }
  long updates() const { return updates_; }

  // Each error stays within these: the estimate is of a wing, not of any number the gust makes.
  static constexpr double kStiffnessRange[2] = {-0.5, 1.0};
  static constexpr double kEffectivenessRange[2] = {-0.8, 1.0};

 private:
  // Regressors of w's two rows: columns phi_k(x), g beta.
  Eigen::Matrix2d regressors(const model::State& x) const;

  model::Params p_;
  model::WingModel model_;
  model::WingModel doubled_;  // k_a[0] twice: f_accel(doubled) - f_accel(model) = phi_k
  double lambda_;             // forgetting factor per update
  Eigen::Vector2d scale_;     // rows normalised by what the full flap does in each
  Eigen::Vector2d theta_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P_;
  double p_max_;  // trace(P) above which P no longer grows (no excitation: no windup)
  long updates_ = 0;
};

}  // namespace gustguard::indi
