#pragma once
// The pitch-plunge wing section with trailing-edge flap and first-order actuator (paper eq. 1-5,
// docs/model.md). One definition serves the plant (with the gust) and the controllers' nominal
// model (gust velocity zero).
#include <Eigen/Dense>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"

namespace gustguard::model {

class WingModel {
 public:
  explicit WingModel(const Params& p);

  const Params& params() const { return p_; }

  // x' for the 5-state model with flap command u = beta_c [rad] and gust velocity g_w [m/s].
  State derivative(const State& x, double beta_c, double gust_mps = 0.0) const;

  // x' together with its Jacobians A = dx'/dx and B = dx'/du (analytic).
  State derivative(const State& x, double beta_c, double gust_mps, StateJacobian* A,
                   InputJacobian* B) const;

  // Input-affine form of the 4-state aeroelastic part with u = beta (paper eq. 6, 17): the
  // accelerations [h'', alpha''] = f_acc(x) + g * beta. f_acc uses the nominal model (no gust).
  Eigen::Vector2d f_accel(const State& x) const;
  const Eigen::Vector2d& g_accel() const { return g_; }

  // Accelerations [h'', alpha''] with the gust, for analysis and tests.
  Eigen::Vector2d accel(const State& x, double gust_mps) const;

 private:
  Params p_;
  Eigen::Matrix2d Minv_;  // inverse of the structural mass matrix
  Eigen::Vector2d g_;     // M^-1 [-q b s c_lb; q b^2 s c_mb]
  double qbs_ = 0.0;      // rho U^2 b s [N]
  double qb2s_ = 0.0;     // rho U^2 b^2 s [N m]
  double c_ma_ = 0.0;
  double ra_ = 0.0;  // (1/2 - a_e) b / U [s]: pitch-rate term in the effective angle
};

}  // namespace gustguard::model
