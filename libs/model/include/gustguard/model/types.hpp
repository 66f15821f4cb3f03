#pragma once
// State and input conventions shared by the plant and every controller (docs/model.md):
// x = [h, alpha, hdot, alphadot, beta], u = beta_c.
#include <Eigen/Dense>

namespace gustguard::model {

inline constexpr int kNx = 5;  // [h m, alpha rad, hdot m/s, alphadot rad/s, beta rad]
inline constexpr int kNu = 1;  // [beta_c rad]

enum StateIndex : int { kH = 0, kAlpha = 1, kHdot = 2, kAlphadot = 3, kBeta = 4 };

using State = Eigen::Matrix<double, kNx, 1>;
using StateJacobian = Eigen::Matrix<double, kNx, kNx>;
using InputJacobian = Eigen::Matrix<double, kNx, 1>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg2rad(double d) { return d * kPi / 180.0; }
inline constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace gustguard::model
