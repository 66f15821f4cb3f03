#pragma once
// The low-pass filter INDI puts on the measured 5-state (docs/indi.md, "Filter, estimate,
// command"): one filter, the same on every channel, run on every 1 kHz sample. It gives the
// filtered state x_f, its time derivative x_f' taken from the filter's own state (no finite
// difference), and u_f = beta_f = x_f[beta].
//
// Prototype, per channel, with natural frequency wn = 2 pi cutoff_hz:
//   order 1: y' = wn (u - y)                              (y' is an output of the state equation)
//   order 2: y'' = wn^2 (u - y) - 2 zeta wn y'            (y' is the second state)
// Discretised by the trapezoidal rule (Tustin, not pre-warped) at dt: the derivative state and the
// position state stay consistent (y_{n+1} = y_n + dt/2 (y'_n + y'_{n+1}) exactly), which matters
// because the estimator subtracts f(x_f) from x_f' and any scale error between them leaks the
// whole acceleration into w. Pre-warping would move the cutoff by (tan(x)/x - 1), 0.1 % at
// 20 Hz and 1 kHz, not worth that inconsistency. Tustin has no half-sample delay at low frequency
// (the zero-order-hold equivalent has), and puts a zero of y' at the Nyquist frequency.
#include <complex>

#include "gustguard/model/types.hpp"

namespace gustguard::indi {

struct FilterConfig {
  int order = 2;            // 1 or 2
  double cutoff_hz = 20.0;  // [Hz] natural frequency wn / (2 pi); the -3 dB point at zeta = 0.7071
  double damping = 0.7071;  // [-] zeta, order 2 only
  double dt_s = 0.001;      // [s] sample period of the measured state
};

class SensorFilter {
 public:
  // Throws std::invalid_argument on a configuration it cannot run (order not 1 or 2, cutoff not
  // positive or at/above Nyquist, damping not positive, dt not positive).
  explicit SensorFilter(const FilterConfig& c);

  const FilterConfig& config() const { return c_; }

  // Sets the filter to rest at x0: x_f = x0, x_f' = 0.
  void reset(const model::State& x0);
  // One measured sample. The first sample (or the first after reset()) starts the filter at rest
  // there. A sample with a non-finite component is rejected: the filter is fed the last accepted
  // sample instead, so that it stays on the 1 kHz clock; returns false and counts it.
  bool update(const model::State& measured);

  bool started() const { return started_; }
  const model::State& x() const { return y_; }        // x_f [SI, rad]
  const model::State& xdot() const { return v_; }     // x_f' [SI/s, rad/s]
  double beta_f() const { return y_[model::kBeta]; }  // u_f [rad]
  long samples() const { return samples_; }           // since the start (or reset), all counted
  long rejected() const { return rejected_; }         // non-finite samples, ever

  // The trapezoidal map per channel, for analysis: z_{n+1} = P z_n + Q (u_n + u_{n+1}) with
  // z = [y, y'] (order 2); order 1 uses P(0,0), Q(0) on y alone (y' = wn (u - y)).
  const Eigen::Matrix2d& transition() const { return P_; }
  const Eigen::Vector2d& input_gain() const { return Q_; }

  // The discrete filter's frequency response at f_hz, from the input to x_f and to x_f'
  // (dimensionless and [1/s]); what a sinusoidal input of that frequency comes out as.
  std::complex<double> response(double f_hz) const;
  std::complex<double> derivative_response(double f_hz) const;

  // A time after which the response to a step stays within `band` (relative) of its final value,
  // derived from the continuous prototype (see the .cpp): for order 1 ln(1/band)/wn, for order 2
  // with zeta < 1 the envelope bound ln(1 / (band sqrt(1 - zeta^2))) / (zeta wn). [s]
  double settling_time_s(double band) const;

 private:
  FilterConfig c_;
  double wn_ = 0.0;  // [rad/s]
  // Trapezoidal update, per channel: z_{n+1} = P z_n + Q (u_n + u_{n+1}), z = [y, y'] (order 2);
  // order 1: y_{n+1} = p y_n + q (u_n + u_{n+1}).
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Q_ = Eigen::Vector2d::Zero();
  bool started_ = false;
  long samples_ = 0, rejected_ = 0;
  model::State u_prev_ = model::State::Zero();  // last accepted input
  model::State y_ = model::State::Zero();
  model::State v_ = model::State::Zero();
};

}  // namespace gustguard::indi
