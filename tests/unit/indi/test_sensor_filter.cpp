// The sensor filter on its own: its discrete frequency response is what it does to a sinusoid,
// its derivative is the derivative of its output, its settling-time bound holds, and a bad sample
// cannot poison it.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

#include "gustguard/indi/sensor_filter.hpp"

using gustguard::indi::FilterConfig;
using gustguard::indi::SensorFilter;
using gustguard::model::kPi;
using gustguard::model::State;

namespace {

// Least-squares fit of a sin(w t) + b cos(w t) + c over samples; returns a + j b scaled so that
// the signal is Re{(b + ... )}: the complex amplitude A with signal = |A| sin(w t + arg A) + c.
std::complex<double> fit_sine(const std::vector<double>& t, const std::vector<double>& y,
                              double w) {
  Eigen::MatrixXd M(static_cast<long>(t.size()), 3);
  Eigen::VectorXd v(static_cast<long>(t.size()));
  for (size_t i = 0; i < t.size(); ++i) {
    M(static_cast<long>(i), 0) = std::sin(w * t[i]);
    M(static_cast<long>(i), 1) = std::cos(w * t[i]);
    M(static_cast<long>(i), 2) = 1.0;
    v(static_cast<long>(i)) = y[i];
  }
  const Eigen::Vector3d p = M.colPivHouseholderQr().solve(v);
  // a sin + b cos = |A| sin(w t + phi), A = a + j b.
  return {p[0], p[1]};
}

std::complex<double> measured_response(const FilterConfig& c, double f_hz, bool derivative) {
  SensorFilter f(c);
  const double w = 2.0 * kPi * f_hz;
  std::vector<double> ts, ys;
  for (int n = 0; n <= 4000; ++n) {
    const double t = n * c.dt_s;
    State u = State::Constant(std::sin(w * t));
    f.update(u);
    if (t >= 2.0) {  // long after the start transient
      ts.push_back(t);
      ys.push_back(derivative ? f.xdot()[2] : f.x()[2]);
    }
  }
  return fit_sine(ts, ys, w);
}

}  // namespace

TEST(Indi, FilterResponseIsWhatASinusoidComesOutAs) {
  for (int order : {1, 2}) {
    for (double fc : {5.0, 20.0, 60.0}) {
      const FilterConfig c{order, fc, 0.7071, 1e-3};
      const SensorFilter f(c);
      for (double fin : {0.5, 2.0, 10.0, 40.0}) {
        const std::complex<double> H = f.response(fin), Hm = measured_response(c, fin, false);
        EXPECT_NEAR(std::abs(Hm - H), 0.0, 1e-6 * std::abs(H)) << order << " " << fc << " " << fin;
        const std::complex<double> D = f.derivative_response(fin),
                                   Dm = measured_response(c, fin, true);
        EXPECT_NEAR(std::abs(Dm - D), 0.0, 1e-6 * std::abs(D)) << order << " " << fc << " " << fin;
      }
    }
  }
}

TEST(Indi, FilterResponseFollowsTheContinuousPrototypeWellBelowNyquist) {
  // 2nd order, zeta = 0.7071: |H(j wn)| = 1/sqrt(2) and the phase at wn is -90 deg; Tustin
  // without pre-warping moves the cutoff by tan(x)/x - 1 with x = wn dt / 2: 0.13 % at 20 Hz.
  const SensorFilter f(FilterConfig{2, 20.0, 0.7071, 1e-3});
  EXPECT_NEAR(std::abs(f.response(20.0)), 1.0 / std::sqrt(2.0), 5e-3);
  EXPECT_NEAR(std::arg(f.response(20.0)), -kPi / 2.0, 5e-3);
  EXPECT_NEAR(std::abs(f.response(0.0)), 1.0, 1e-12);
  // The derivative output is j w times the position output (up to Tustin's warping).
  const std::complex<double> ratio = f.derivative_response(2.0) / f.response(2.0);
  EXPECT_NEAR(ratio.real(), 0.0, 1e-3 * 2.0 * kPi * 2.0);
  EXPECT_NEAR(ratio.imag(), 2.0 * kPi * 2.0, 1e-3 * 2.0 * kPi * 2.0);
}

TEST(Indi, FilterDerivativeOfARampIsItsSlope) {
  for (int order : {1, 2}) {
    SensorFilter f(FilterConfig{order, 20.0, 0.7071, 1e-3});
    const double slope = 3.7;  // [1/s]
    for (int n = 0; n <= 1000; ++n) f.update(State::Constant(slope * n * 1e-3));
    EXPECT_NEAR(f.xdot()[1], slope, 1e-9 * slope) << order;
    // and the output lags the ramp by the filter's group delay at 0 Hz: 2 zeta / wn (order 2),
    // 1 / wn (order 1).
    const double wn = 2.0 * kPi * 20.0;
    const double lag = order == 2 ? 2.0 * 0.7071 / wn : 1.0 / wn;
    EXPECT_NEAR(slope * 1.0 - f.x()[1], slope * lag, 1e-3 * slope * lag) << order;
  }
}

TEST(Indi, FilterSettlingTimeBoundHoldsForItsStepResponse) {
  for (int order : {1, 2}) {
    for (double zeta : {0.5, 0.7071, 1.0, 1.5}) {
      if (order == 1 && zeta != 0.7071) continue;
      SensorFilter f(FilterConfig{order, 20.0, zeta, 1e-3});
      const double ts = f.settling_time_s(0.02);
      f.update(State::Zero());
      double last_outside = 0.0;  // [s] last time the step response was outside 2 %
      for (int n = 1; n <= 2000; ++n) {
        f.update(State::Ones());
        if (std::fabs(f.x()[0] - 1.0) > 0.02) last_outside = n * 1e-3;
      }
      // The trapezoidal rule takes the step as a ramp over its first sample: half a sample late,
      // so the discrete response may trail the continuous bound by up to one sample.
      EXPECT_LE(last_outside, ts + 1e-3) << order << " " << zeta;
      // A bound, but not a loose one: the response is still outside the band at 60 % of it.
      EXPECT_GE(last_outside, 0.6 * ts) << order << " " << zeta;
    }
  }
}

TEST(Indi, FilterRejectsANonfiniteSampleAndHoldsTheLastGoodOne) {
  SensorFilter f(FilterConfig{2, 20.0, 0.7071, 1e-3});
  SensorFilter ref(FilterConfig{2, 20.0, 0.7071, 1e-3});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  State good = State::Constant(0.1);
  State bad = good;
  bad[3] = nan;
  bad[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(f.update(bad));  // before the first good sample: nothing to start from
  EXPECT_FALSE(f.started());
  for (int n = 0; n < 50; ++n) {
    f.update(good);
    ref.update(good);
  }
  EXPECT_FALSE(f.update(bad));
  ref.update(good);  // what holding the last good sample means
  EXPECT_TRUE(f.x().allFinite());
  EXPECT_TRUE(f.xdot().allFinite());
  EXPECT_EQ(f.x(), ref.x());
  EXPECT_EQ(f.xdot(), ref.xdot());
  EXPECT_EQ(f.rejected(), 2);
}

TEST(Indi, FilterConfigureFailsWithAnOrderOrCutoffItCannotRun) {
  EXPECT_THROW(SensorFilter(FilterConfig{3, 20.0, 0.7, 1e-3}), std::invalid_argument);
  EXPECT_THROW(SensorFilter(FilterConfig{2, 0.0, 0.7, 1e-3}), std::invalid_argument);
  EXPECT_THROW(SensorFilter(FilterConfig{2, 500.0, 0.7, 1e-3}), std::invalid_argument);
  EXPECT_THROW(SensorFilter(FilterConfig{2, 20.0, 0.0, 1e-3}), std::invalid_argument);
  EXPECT_NO_THROW(SensorFilter(FilterConfig{1, 20.0, 0.0, 1e-3}));  // damping unused at order 1
}
