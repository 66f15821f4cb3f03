#include "gustguard/model/wing_model.hpp"

#include <cmath>

namespace gustguard::model {
namespace {

// k_a(a) = c0 (1 + c1 a + c2 a^2 + c3 a^3 + c4 a^4) and its derivative.
inline double ka(const std::array<double, 5>& c, double a) {
  return c[0] * (1.0 + a * (c[1] + a * (c[2] + a * (c[3] + a * c[4]))));
}
inline double ka_prime(const std::array<double, 5>& c, double a) {
  return c[0] * (c[1] + a * (2.0 * c[2] + a * (3.0 * c[3] + a * 4.0 * c[4])));
}

}  // namespace

WingModel::WingModel(const Params& p) : p_(p) {
  Eigen::Matrix2d M;
  const double s_a = p.m_w * p.x_a() * p.b;
  M << p.m_t, s_a, s_a, p.I_a();
  Minv_ = M.inverse();
  const double q = p.rho * p.U * p.U;
  qbs_ = q * p.b * p.s;
  qb2s_ = q * p.b * p.b * p.s;
  c_ma_ = p.c_ma();
  ra_ = (0.5 - p.a_e) * p.b / p.U;
  g_ = Minv_ * Eigen::Vector2d(-qbs_ * p.c_lb, qb2s_ * p.c_mb);
}

State WingModel::derivative(const State& x, double beta_c, double gust_mps) const {
  return derivative(x, beta_c, gust_mps, nullptr, nullptr);
}

State WingModel::derivative(const State& x, double beta_c, double gw, StateJacobian* A,
                            InputJacobian* B) const {
  const double h = x[kH], a = x[kAlpha], hd = x[kHdot], ad = x[kAlphadot], beta = x[kBeta];
  const double U = p_.U;
  // Disturbed angle a_w = atan2(U sin a - g_w, U cos a); equals a when g_w = 0, |a| < pi/2.
  const double ys = U * std::sin(a) - gw, xc = U * std::cos(a);
  const double aw = (gw == 0.0) ? a : std::atan2(ys, xc);
  const double daw = (gw == 0.0) ? 1.0 : U * (U - gw * std::sin(a)) / (ys * ys + xc * xc);
  const double a_eff = aw + hd / U + ra_ * ad;  // effective angle of attack [rad]
  const double L = qbs_ * (p_.c_la * a_eff + p_.c_lb * beta);
  const double Mo = qb2s_ * (c_ma_ * a_eff + p_.c_mb * beta);
  const double a_k = (p_.gust_coupling == GustCoupling::kPaper) ? aw : a;
  const double Mk = ka(p_.k_a, a_k) * a_k;
  const double kh = p_.k_h0 * (1.0 + p_.k_h2 * h * h);
  const Eigen::Vector2d F(-p_.c_h * hd - kh * h - L, -p_.c_a * ad - Mk + Mo);
  const Eigen::Vector2d acc = Minv_ * F;

  State dx;
  dx << hd, ad, acc[0], acc[1], p_.w_c * (beta_c - beta);

  if (A != nullptr) {
    const double dMk_dak = ka_prime(p_.k_a, a_k) * a_k + ka(p_.k_a, a_k);
    const double dMk_da = (p_.gust_coupling == GustCoupling::kPaper) ? dMk_dak * daw : dMk_dak;
    Eigen::Matrix<double, 2, 5> dF;
    dF << -p_.k_h0 * (1.0 + 3.0 * p_.k_h2 * h * h), -qbs_ * p_.c_la * daw,
        -p_.c_h - qbs_ * p_.c_la / U, -qbs_ * p_.c_la * ra_, -qbs_ * p_.c_lb,  //
        0.0, -dMk_da + qb2s_ * c_ma_ * daw, qb2s_ * c_ma_ / U, -p_.c_a + qb2s_ * c_ma_ * ra_,
        qb2s_ * p_.c_mb;
    A->setZero();
    (*A)(kH, kHdot) = 1.0;
    (*A)(kAlpha, kAlphadot) = 1.0;
    A->block<2, 5>(2, 0) = Minv_ * dF;
    (*A)(kBeta, kBeta) = -p_.w_c;
  }
  if (B != nullptr) {
    B->setZero();
    (*B)(kBeta) = p_.w_c;
  }
  return dx;
}

Eigen::Vector2d WingModel::f_accel(const State& x) const {
  State xs = x;
  xs[kBeta] = 0.0;
  return accel(xs, 0.0);
}

Eigen::Vector2d WingModel::accel(const State& x, double gust_mps) const {
  const State dx = derivative(x, 0.0, gust_mps);
  return Eigen::Vector2d(dx[kHdot], dx[kAlphadot]);
}

}  // namespace gustguard::model
