// INDI closing the loop on the wing through the indi stage, with the NMPC plan held at zero: a
// disturbance the flap can cancel inside its limits must leave no residue.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gustguard/indi/command_law.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"
#include "plans.hpp"
#include "scenarios.hpp"
#include "wing_plant.hpp"

using namespace gustguard;
using model::deg2rad;

namespace {

// Where the bounded law settles for a constant beta_d: beta = u_c(u0 = 0, beta_d, beta_f = beta).
// u_c - beta falls monotonically in beta, so bisection finds it. The tanh compresses the command
// (du tanh(X / du) < X), so the flap stops a little short of beta_d: by about
// beta_d^3 / (3 du^2 (1 + k_u)) for small beta_d, which is what remains of the residue.
double law_fixed_point(double beta_d, double k_u, double limit) {
  double lo = -limit, hi = limit;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f = indi::bounded_command(0.0, beta_d, mid, k_u, limit).u_c - mid;
    (f > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Tick {
  double t;
  scheme::CommandSample c;
  scheme::ResidueSample r;
  model::State x;
};

std::vector<Tick> run_loop(const scenario::Scenario& s, const test::Disturbance& d,
                           double duration_s, const nmpc::Plan* plan) {
  test::WingPlant plant(s.params, d);
  auto stage = scheme::make_indi_stage(s);
  std::vector<Tick> out;
  double beta_c = 0.0;
  const long n = std::lround(duration_s / 1e-3);
  for (long seq = 0; seq <= n; ++seq) {
    stage->on_sample(seq, plant.t(), plant.x());
    if (seq % 10 == 0) {
      Tick k{plant.t(), {}, {}, plant.x()};
      k.c = stage->command({seq / 10, seq}, plan, 0, &k.r);
      beta_c = k.c.beta_c;
      out.push_back(k);
    }
    if (seq < n) plant.step(beta_c);
  }
  return out;
}

}  // namespace

TEST(Indi, ResidueOfACancellableDisturbanceTendsToZeroWithIndiAlone) {
  const scenario::Scenario s = test::paper_scenario("indi_robust_nmpc");
  const model::WingModel m(s.params);
  const double c = deg2rad(3.0);  // [rad] the flap the disturbance is worth: well inside 10 deg
  const Eigen::Vector2d g = m.g_accel();
  const double t0 = 0.2;  // [s]
  const nmpc::Plan plan = test::zero_plan();
  const auto ticks = run_loop(
      s, [&](double t) { return t >= t0 ? Eigen::Vector2d(c * g) : Eigen::Vector2d(0, 0); }, 3.0,
      &plan);
  const double d_alpha = std::fabs(c * g[1]);  // [rad/s^2]
  // The flap should settle where the law's fixed point for beta_d = -c is; the residue left is
  // g (c + beta*), the tanh's compression, not an estimation error.
  const double beta_star = law_fixed_point(-c, s.indi.k_u, s.params.beta_max);
  const double res_expected = g[1] * (c + beta_star);  // [rad/s^2]
  double early = 0.0, late_err = 0.0, late_beta_err = 0.0;
  for (const Tick& k : ticks) {
    ASSERT_LE(std::fabs(k.c.beta_c), s.params.beta_max);
    if (k.t > t0 && k.t < t0 + 0.1) early = std::max(early, std::fabs(k.r.w_res_alpha));
    if (k.t >= 2.0) {
      late_err = std::max(late_err, std::fabs(k.r.w_res_alpha - res_expected));
      late_beta_err = std::max(late_beta_err, std::fabs(k.x[model::kBeta] - beta_star));
      EXPECT_TRUE(k.r.valid);
      EXPECT_FALSE(k.c.fallback);
    }
  }
  // Right after the step the residue is of the disturbance's size; then it goes, down to the
  // law's own remainder, which is below 1 % of the disturbance here.
  EXPECT_GT(early, 0.5 * d_alpha);
  EXPECT_LT(std::fabs(res_expected), 0.01 * d_alpha);
  EXPECT_LT(late_err, 1e-3 * d_alpha);
  EXPECT_LT(late_beta_err, 1e-3 * c);  // the flap sits where the law puts it, about -c
  // The estimate itself is the disturbance (INDI does not fight its own flap).
  EXPECT_NEAR(ticks.back().r.w_alpha, c * g[1], 0.01 * d_alpha);
}

// The remainder of the tanh law shrinks as the disturbance does (third order in beta_d): a
// disturbance of a tenth the size leaves a residue about a thousandth the size, so the residue
// of a small cancellable disturbance does tend to zero.
TEST(Indi, TanhLawRemainderVanishesWithTheDisturbance) {
  const double k_u = 4.0, L = deg2rad(10.0);
  const double r1 = deg2rad(3.0) + law_fixed_point(-deg2rad(3.0), k_u, L);
  const double r2 = deg2rad(0.3) + law_fixed_point(-deg2rad(0.3), k_u, L);
  EXPECT_GT(r1, 0.0);
  EXPECT_NEAR(r2 / r1, 1e-3, 1e-4);
}
