// The disturbance estimator (eq. 11) on the wing: a known extra term on alpha'' is what INDI must
// find, through its filter and nothing else.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "gustguard/indi/disturbance_estimator.hpp"
#include "gustguard/indi/sensor_filter.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "paper_params.hpp"
#include "wing_plant.hpp"

using namespace gustguard;
using gustguard::model::kPi;

namespace {

struct Record {
  std::vector<double> t, w_h, w_alpha, alpha;
};

// Flap held at zero; the estimate at every 1 kHz sample.
Record run(const indi::FilterConfig& fc, const test::Disturbance& d, double duration_s) {
  const model::Params& p = test::paper_params();
  test::WingPlant plant(p, d);
  indi::SensorFilter filter(fc);
  const indi::DisturbanceEstimator est(p);
  Record r;
  const long n = std::lround(duration_s / 1e-3);
  for (long i = 0; i <= n; ++i) {
    filter.update(plant.x());
    const Eigen::Vector2d w = est.estimate(filter.x(), filter.xdot());
    r.t.push_back(plant.t());
    r.w_h.push_back(w[0]);
    r.w_alpha.push_back(w[1]);
    r.alpha.push_back(plant.x()[model::kAlpha]);
    if (i < n) plant.step(0.0);
  }
  return r;
}

std::complex<double> fit_sine(const Record& r, const std::vector<double>& y, double w, double t0,
                              double t1) {
  std::vector<long> idx;
  for (size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] >= t0 && r.t[i] < t1) idx.push_back(static_cast<long>(i));
  }
  Eigen::MatrixXd M(static_cast<long>(idx.size()), 3);
  Eigen::VectorXd v(static_cast<long>(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) {
    const double t = r.t[static_cast<size_t>(idx[k])];
    M(static_cast<long>(k), 0) = std::sin(w * t);
    M(static_cast<long>(k), 1) = std::cos(w * t);
    M(static_cast<long>(k), 2) = 1.0;
    v(static_cast<long>(k)) = y[static_cast<size_t>(idx[k])];
  }
  const Eigen::Vector3d c = M.colPivHouseholderQr().solve(v);
  return {c[0], c[1]};  // a sin + b cos = |A| sin(w t + arg A)
}

// The scenario's default filter, and others around it.
const scenario::IndiConfig kDefault{};
const indi::FilterConfig kFilters[] = {
    {kDefault.filter_order, kDefault.filter_cutoff_hz, kDefault.filter_damping, 1e-3},
    {2, 20.0, 0.7071, 1e-3},
    {1, 20.0, 0.0, 1e-3},
    {2, 10.0, 0.7071, 1e-3}};

}  // namespace

// A constant d on alpha'' from t0. The estimate is w = H * (d step) plus what the nonlinear f does
// to the filtered state (small for small motion): the filter's step response. Its settling time to
// 2 % follows from the filter's poles (SensorFilter::settling_time_s): for order 2,
// 1 - y(t) = exp(-zeta wn t) sin(wd t + phi) / sqrt(1 - zeta^2), so |1 - y| <= 2 % once
// exp(-zeta wn t) <= 0.02 sqrt(1 - zeta^2), t_s = ln(1 / (0.02 sqrt(1 - zeta^2))) / (zeta wn):
// 4.26 / (zeta wn) = 48 ms at 20 Hz, zeta = 0.7071. For the default zeta = 1 (double pole),
// 1 - y = (1 + wn t) exp(-wn t), which falls monotonically: 2 % at wn t = 5.83, 18.6 ms at 50 Hz.
// For order 1, t_s = ln(50) / wn = 31 ms at 20 Hz.
TEST(Indi, ConstantDisturbanceEstimateSettlesWithin2PercentInTheFiltersTime) {
  // [rad/s^2]: moves pitch by 1 deg in the transient. Much larger (about 5) kicks the wing into
  // its limit cycle, where f's nonlinearity makes the filtered f(x) and f(filtered x) differ.
  const double d = 1.0;
  const double t0 = 0.2;  // [s]
  for (const indi::FilterConfig& fc : kFilters) {
    const indi::SensorFilter f(fc);
    const double ts = f.settling_time_s(0.02);
    const Record r = run(
        fc, [&](double t) { return Eigen::Vector2d(0.0, t >= t0 ? d : 0.0); }, 3.0);
    double worst_after = 0.0, worst_h = 0.0, peak_alpha = 0.0;
    for (size_t i = 0; i < r.t.size(); ++i) {
      if (r.t[i] >= t0 + ts) worst_after = std::max(worst_after, std::fabs(r.w_alpha[i] - d));
      worst_h = std::max(worst_h, std::fabs(r.w_h[i]));
      peak_alpha = std::max(peak_alpha, std::fabs(r.alpha[i]));
    }
    EXPECT_LE(worst_after, 0.02 * d) << "order " << fc.order << " fc " << fc.cutoff_hz;
    // Nothing appears on the plunge row: at most what the pitch row's 2 % would scale to.
    EXPECT_LE(worst_h, 0.02 * d) << "order " << fc.order << " fc " << fc.cutoff_hz;
    // The wing really moved (the estimate is not right merely because nothing happened).
    EXPECT_GT(peak_alpha, 0.01) << "order " << fc.order;
    // And the estimate is not there before the filter can have it: just after the step it is
    // still far off (a test that could not fail would pass here too).
    const size_t i_early = static_cast<size_t>(std::lround((t0 + 0.2 * ts) / 1e-3));
    EXPECT_GT(std::fabs(r.w_alpha[i_early] - d), 0.1 * d);
  }
}

// A 2 Hz sine on alpha''. Near the wing's pitch mode (11.7 rad/s) the motion is large (0.5 rad/s^2
// already excites the limit cycle), so the amplitude keeps the wing near linear (0.6 deg); what
// INDI then returns is the disturbance through the filter's own discrete frequency response
// H(2 Hz): amplitude |H| A and lag -arg(H) / w.
TEST(Indi, SineDisturbanceEstimateMatchesTheFiltersFrequencyResponse) {
  const double A = 0.1;              // [rad/s^2]
  const double w = 2.0 * kPi * 2.0;  // [rad/s]
  for (const indi::FilterConfig& fc : kFilters) {
    const indi::SensorFilter f(fc);
    const std::complex<double> H = f.response(2.0);
    const Record r = run(
        fc, [&](double t) { return Eigen::Vector2d(0.0, A * std::sin(w * t)); }, 3.0);
    const std::complex<double> got = fit_sine(r, r.w_alpha, w, 1.0, 3.0);
    const double amp_expected = A * std::abs(H), amp = std::abs(got);
    const double lag_expected = -std::arg(H) / w, lag = -std::arg(got) / w;  // [s]
    EXPECT_NEAR(amp, amp_expected, 0.02 * amp_expected) << "order " << fc.order;
    EXPECT_NEAR(lag, lag_expected, 0.02 * lag_expected) << "order " << fc.order;
    double peak_alpha = 0.0;
    for (double a : r.alpha) peak_alpha = std::max(peak_alpha, std::fabs(a));
    EXPECT_GT(peak_alpha, 0.005) << "order " << fc.order;  // [rad] the wing did move
  }
}
