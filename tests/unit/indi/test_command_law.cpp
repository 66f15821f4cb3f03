// The bounded command law (eq. 23-24 with du), the desired deflection (eq. 22) and the residue
// (eq. 14) against closed forms, and the law's limits over a randomized sweep of its inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "gustguard/indi/command_law.hpp"
#include "gustguard/model/types.hpp"

using namespace gustguard::indi;
using gustguard::model::deg2rad;

namespace {
constexpr double kLimit = deg2rad(10.0);  // [rad]
const double kInf = std::numeric_limits<double>::infinity();
const double kNan = std::numeric_limits<double>::quiet_NaN();
}  // namespace

TEST(Indi, CommandStaysInsideTheLimitsForEveryInput) {
  std::mt19937_64 rng(20240611);
  const double specials[] = {0.0,
                             -0.0,
                             kLimit,
                             -kLimit,
                             1e-310,
                             -1e-310,
                             1e300,
                             -1e300,
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             kInf,
                             -kInf,
                             kNan};
  std::uniform_int_distribution<int> pick(0, 3);
  std::uniform_int_distribution<size_t> special(0, std::size(specials) - 1);
  std::uniform_real_distribution<double> small(-2.0 * kLimit, 2.0 * kLimit);
  std::uniform_real_distribution<double> expo(-300.0, 300.0);
  auto draw = [&]() {
    switch (pick(rng)) {
      case 0:
        return specials[special(rng)];
      case 1:
        return small(rng);
      case 2:
        return std::copysign(std::pow(10.0, expo(rng)), small(rng));
      default:
        return 0.5 * small(rng);
    }
  };
  long n_nonfinite = 0, n_saturated = 0;
  for (int n = 0; n < 200000; ++n) {
    const double u0 = draw(), beta_d = draw(), beta_f = draw();
    const double k_u = (n % 3 == 0) ? 4.0 : std::fabs(draw());
    const Command c = bounded_command(u0, beta_d, beta_f, k_u, kLimit);
    ASSERT_TRUE(std::isfinite(c.u_c)) << u0 << " " << beta_d << " " << beta_f << " " << k_u;
    ASSERT_LE(std::fabs(c.u_c), kLimit) << u0 << " " << beta_d << " " << beta_f << " " << k_u;
    const bool any_nonfinite = !std::isfinite(u0) || !std::isfinite(beta_d) ||
                               !std::isfinite(beta_f) || !std::isfinite(k_u);
    if (any_nonfinite) {
      ASSERT_TRUE(c.nonfinite);
      // The nominal input, clamped; 0 when that is not finite either.
      ASSERT_EQ(c.u_c, std::isfinite(u0) ? std::clamp(u0, -kLimit, kLimit) : 0.0);
    }
    n_nonfinite += c.nonfinite;
    n_saturated += c.saturated;
    ASSERT_EQ(c.saturated, std::fabs(c.u_c) >= 0.99 * kLimit);
  }
  // The sweep did reach both the flagged and the saturated cases.
  EXPECT_GT(n_nonfinite, 1000);
  EXPECT_GT(n_saturated, 1000);
}

TEST(Indi, CommandIsU0PlusXForSmallXAndU0WhereDuIsZero) {
  // X = -k_u (beta_f - beta_d) + beta_d - u0 = -4 (0.01 - 0.0105) + 0.0105 - 0.01 = 0.0025.
  const double u0 = 0.01, beta_d = 0.0105, beta_f = 0.01, X = 0.0025;
  const double du = kLimit - u0;
  const Command c = bounded_command(u0, beta_d, beta_f, 4.0, kLimit);
  EXPECT_NEAR(c.u_c, u0 + du * std::tanh(X / du), 1e-15);
  EXPECT_NEAR(c.u_c, u0 + X, 1e-3 * X);  // tanh(s) = s - s^3/3: 0.01 % off at this X
  EXPECT_FALSE(c.saturated);
  EXPECT_FALSE(c.nonfinite);
  // Negative X uses du = u0 + L.
  const Command n = bounded_command(u0, -0.05, 0.0, 4.0, kLimit);
  const double Xn = -4.0 * (0.0 + 0.05) - 0.05 - u0;
  EXPECT_NEAR(n.u_c, u0 + (u0 + kLimit) * std::tanh(Xn / (u0 + kLimit)), 1e-15);
  // u0 at the limit and X >= 0: du = 0, the command is u0.
  const Command z = bounded_command(kLimit, 1.0, 0.0, 4.0, kLimit);
  EXPECT_EQ(z.u_c, kLimit);
  EXPECT_TRUE(z.saturated);
  // u0 beyond the limit is clamped before the law (else du < 0 would push u_c outside).
  EXPECT_EQ(bounded_command(0.5, 1.0, 0.0, 4.0, kLimit).u_c, kLimit);
}

TEST(Indi, DesiredDeflectionIsThePseudoInverseSolution) {
  const Eigen::Vector2d g(-5.87, -24.6);  // [m/s^2/rad, 1/s^2] about the paper wing's
  // A disturbance in the span of g is cancelled exactly by moving the flap by -c.
  const double c = deg2rad(3.0), beta_ref = deg2rad(1.0);
  EXPECT_NEAR(desired_deflection(g, beta_ref, c * g), beta_ref - c, 1e-15);
  // A disturbance orthogonal to g cannot be touched by the flap: beta_d stays on the plan.
  const Eigen::Vector2d orth(g[1], -g[0]);
  EXPECT_NEAR(desired_deflection(g, beta_ref, orth), beta_ref, 1e-15);
  // General w: pinv(g) = g' / (g' g).
  const Eigen::Vector2d w(0.3, -7.0);
  EXPECT_NEAR(desired_deflection(g, beta_ref, w), beta_ref - g.dot(w) / g.squaredNorm(), 1e-15);
  // Weighting only the pitch row: beta_d cancels w_alpha alone.
  EXPECT_NEAR(desired_deflection(g, beta_ref, w, Eigen::Vector2d(0.0, 1.0)), beta_ref - w[1] / g[1],
              1e-15);
  // No authority: stay on the plan.
  EXPECT_EQ(desired_deflection(Eigen::Vector2d::Zero(), beta_ref, w), beta_ref);
}

TEST(Indi, ResidueIsTheDisturbanceLeftAfterTheFlapMovedOffThePlan) {
  const Eigen::Vector2d g(-5.87, -24.6), w(0.5, 12.0);
  const Eigen::Vector2d r = residue(w, g, 0.02, 0.05);
  EXPECT_NEAR(r[0], 0.5 + -5.87 * (0.02 - 0.05), 1e-14);
  EXPECT_NEAR(r[1], 12.0 + -24.6 * (0.02 - 0.05), 1e-14);
  // The flap exactly where INDI wants it, for a disturbance in the span of g: nothing left.
  const double c = 0.03;
  EXPECT_NEAR(residue(c * g, g, 0.01 - c, 0.01).norm(), 0.0, 1e-14);
}

TEST(Indi, ClampedCommandHoldsTheLimitsAndFlagsNonfinite) {
  EXPECT_EQ(clamped_command(0.05, kLimit).u_c, 0.05);
  EXPECT_EQ(clamped_command(1.0, kLimit).u_c, kLimit);
  EXPECT_EQ(clamped_command(-kInf, kLimit).u_c, 0.0);
  EXPECT_TRUE(clamped_command(kNan, kLimit).nonfinite);
  EXPECT_TRUE(clamped_command(-1.0, kLimit).saturated);
}
