#include "gustguard/indi/sensor_filter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gustguard::indi {

using model::kNx;
using model::kPi;
using model::State;

SensorFilter::SensorFilter(const FilterConfig& c) : c_(c) {
  if (c.order != 1 && c.order != 2) {
    throw std::invalid_argument("indi filter order must be 1 or 2, got " + std::to_string(c.order));
  }
  if (!(c.dt_s > 0.0) || !std::isfinite(c.dt_s)) {
    throw std::invalid_argument("indi filter sample period must be positive");
  }
  if (!(c.cutoff_hz > 0.0) || !(c.cutoff_hz < 0.5 / c.dt_s)) {
    throw std::invalid_argument("indi filter cutoff must be in (0, Nyquist), got " +
                                std::to_string(c.cutoff_hz) + " Hz");
  }
  if (c.order == 2 && (!(c.damping > 0.0) || !std::isfinite(c.damping))) {
    throw std::invalid_argument("indi filter damping must be positive");
  }
  wn_ = 2.0 * kPi * c.cutoff_hz;
  const double h = 0.5 * c.dt_s;
  if (c.order == 1) {
    // y' = wn (u - y): (1 + wn h) y_{n+1} = (1 - wn h) y_n + wn h (u_n + u_{n+1}).
    P_(0, 0) = (1.0 - wn_ * h) / (1.0 + wn_ * h);
    Q_(0) = wn_ * h / (1.0 + wn_ * h);
  } else {
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -wn_ * wn_, -2.0 * c.damping * wn_;
    const Eigen::Vector2d B(0.0, wn_ * wn_);
    const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d Minv = (I - h * A).inverse();
    P_ = Minv * (I + h * A);
    Q_ = Minv * B * h;
  }
}

void SensorFilter::reset(const State& x0) {
  y_ = x0;
  v_.setZero();
  u_prev_ = x0;
  started_ = true;
  samples_ = 0;  // the settling clock starts again; rejected_ keeps counting
}

bool SensorFilter::update(const State& measured) {
  const bool finite = measured.allFinite();
  if (!started_) {
    if (!finite) {
      ++rejected_;
      return false;  // nothing to hold yet: wait for a good first sample
    }
    reset(measured);
    samples_ = 1;
    return true;
  }
  const State& u = finite ? measured : u_prev_;
  if (c_.order == 1) {
    y_ = P_(0, 0) * y_ + Q_(0) * (u_prev_ + u);
    v_ = wn_ * (u - y_);  // the state equation itself: the derivative the filter has now
  } else {
    for (int i = 0; i < kNx; ++i) {
      const double y = y_[i], v = v_[i], us = u_prev_[i] + u[i];
      y_[i] = P_(0, 0) * y + P_(0, 1) * v + Q_(0) * us;
      v_[i] = P_(1, 0) * y + P_(1, 1) * v + Q_(1) * us;
    }
  }
  u_prev_ = u;
  ++samples_;
  if (!finite) ++rejected_;
  return finite;
}

std::complex<double> SensorFilter::response(double f_hz) const {
  const std::complex<double> z = std::polar(1.0, 2.0 * kPi * f_hz * c_.dt_s);
  if (c_.order == 1) return Q_(0) * (1.0 + z) / (z - P_(0, 0));
  // Z = (z I - P)^-1 Q (1 + z) U; first component.
  const std::complex<double> a = z - P_(0, 0), b = -P_(0, 1), c = -P_(1, 0), d = z - P_(1, 1);
  const std::complex<double> det = a * d - b * c;
  return (d * Q_(0) - b * Q_(1)) * (1.0 + z) / det;
}

std::complex<double> SensorFilter::derivative_response(double f_hz) const {
  const std::complex<double> z = std::polar(1.0, 2.0 * kPi * f_hz * c_.dt_s);
  if (c_.order == 1) return wn_ * (1.0 - response(f_hz));
  const std::complex<double> a = z - P_(0, 0), b = -P_(0, 1), c = -P_(1, 0), d = z - P_(1, 1);
  const std::complex<double> det = a * d - b * c;
  return (-c * Q_(0) + a * Q_(1)) * (1.0 + z) / det;
}

double SensorFilter::settling_time_s(double band) const {
  // Step response error e(t) = 1 - y(t) of the continuous prototype:
  //   order 1: e = exp(-wn t)                         -> e <= band after ln(1/band) / wn.
  //   order 2, zeta < 1: e = exp(-zeta wn t) sin(wd t + phi) / sqrt(1 - zeta^2), so
  //     |e| <= exp(-zeta wn t) / sqrt(1 - zeta^2)     -> ln(1 / (band sqrt(1 - zeta^2))) / (zeta
  //     wn).
  //   zeta > 1: poles p1 < p2, e = (p2 exp(-p1 t) - p1 exp(-p2 t)) / (p2 - p1)
  //     <= p2 / (p2 - p1) exp(-p1 t)                  -> ln(p2 / ((p2 - p1) band)) / p1.
  //   zeta = 1: e = (1 + wn t) exp(-wn t), monotone: solved by bisection.
  // The Tustin filter at 1 kHz follows the prototype to well within these bounds' slack.
  if (c_.order == 1) return std::log(1.0 / band) / wn_;
  const double z = c_.damping;
  if (z < 1.0 - 1e-9) return std::log(1.0 / (band * std::sqrt(1.0 - z * z))) / (z * wn_);
  if (z > 1.0 + 1e-9) {
    const double r = std::sqrt(z * z - 1.0);
    const double p1 = wn_ * (z - r), p2 = wn_ * (z + r);
    return std::log(p2 / ((p2 - p1) * band)) / p1;
  }
  double lo = 0.0, hi = 1.0;
  while ((1.0 + hi) * std::exp(-hi) > band) hi *= 2.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((1.0 + mid) * std::exp(-mid) > band ? lo : hi) = mid;
  }
  return hi / wn_;
}

}  // namespace gustguard::indi
