// The degraded law (docs/indi.md, "Degraded mode"): an LQR on the linearised nominal model,
// sampled at the control period; the indi stage commands it, through INDI, on ticks without a
// usable plan.
#include <gtest/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "gustguard/model/params.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/scheme/degraded_law.hpp"
#include "gustguard/scheme/stages.hpp"
#include "scenarios.hpp"

using namespace gustguard;

namespace {

scheme::DegradedLaw law(double scale) {
  scheme::DegradedLaw::Weights w = scheme::DegradedLaw::nmpc_weights(0.01);
  w.r *= scale;
  return scheme::DegradedLaw(test::paper_params(), 0.01, w);
}

}  // namespace

TEST(DegradedLaw, IsTheLqrOfTheSampledLinearisation) {
  const scheme::DegradedLaw l = law(30.0);
  EXPECT_TRUE(l.gain().allFinite());
  EXPECT_LT(l.closed_loop_radius(), 1.0);
  // The Riccati solution is stationary: K = (R + B'PB)^-1 B'PA at the fixed point. Check the
  // optimality condition differently: a perturbed gain costs more over a long simulation of the
  // sampled linear model.
  const model::Params& p = test::paper_params();
  model::StateJacobian A;
  model::InputJacobian B;
  model::WingModel(p).derivative(model::State::Zero(), 0.0, 0.0, &A, &B);
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.topLeftCorner<5, 5>() = A * 0.01;
  M.topRightCorner<5, 1>() = B * 0.01;
  const Eigen::Matrix<double, 6, 6> E = M.exp();
  const model::StateJacobian Ad = E.topLeftCorner<5, 5>();
  const model::InputJacobian Bd = E.topRightCorner<5, 1>();
  scheme::DegradedLaw::Weights w = scheme::DegradedLaw::nmpc_weights(0.01);
  w.r *= 30.0;
  auto cost = [&](const Eigen::Matrix<double, 1, 5>& K) {
    model::State x = model::State::Zero();
    x[model::kAlpha] = 0.05;
    x[model::kAlphadot] = 0.5;
    double J = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const double u = -(K * x)(0, 0);
      J += x.dot(w.q.asDiagonal() * x) + w.r * u * u;
      x = Ad * x + Bd * u;
    }
    return J;
  };
  const double J0 = cost(l.gain());
  for (int i = 0; i < 5; ++i) {
    Eigen::Matrix<double, 1, 5> K = l.gain();
    K[i] *= 1.05;
    EXPECT_GT(cost(K), J0) << "gain entry " << i;
    K[i] = l.gain()[i] * 0.95;
    EXPECT_GT(cost(K), J0) << "gain entry " << i;
  }
}

TEST(DegradedLaw, CommandsWithinTheFlapLimitsAndPredictsTheActuator) {
  const scheme::DegradedLaw l = law(30.0);
  const double max = test::paper_params().beta_max;
  model::State x = model::State::Zero();
  EXPECT_EQ(l.u0(x), 0.0);
  x[model::kAlpha] = 5.0;  // far outside the linear range: the command saturates
  EXPECT_NEAR(std::fabs(l.u0(x)), max, 1e-15);
  x[model::kAlpha] = std::nan("");
  EXPECT_EQ(l.u0(x), 0.0);
  // beta' = w_c (u - beta) over 10 ms.
  EXPECT_NEAR(l.beta_ref(0.0, 0.1), 0.1 * (1.0 - std::exp(-60.0 * 0.01)), 1e-15);
}

TEST(DegradedLaw, IndiStageCommandsItWithoutAUsablePlan) {
  // Compensation off: the degraded mode turns INDI on.
  scenario::Scenario s = test::paper_scenario("robust_nmpc");
  auto st = scheme::make_indi_stage(s);
  model::State x = model::State::Zero();
  x[model::kAlpha] = 0.02;
  for (long i = 0; i <= 200; ++i) st->on_sample(i, i * 1e-3, x);
  scheme::ResidueSample r;
  const scheme::CommandSample c = st->command({20, 200}, nullptr, 0, &r);
  EXPECT_TRUE(c.fallback);
  EXPECT_NE(c.u0, 0.0);
  EXPECT_NE(c.beta_d, c.beta_ref);  // INDI is on
  s.degraded.law = "zero_plan";
  auto zero = scheme::make_indi_stage(s);
  for (long i = 0; i <= 200; ++i) zero->on_sample(i, i * 1e-3, x);
  const scheme::CommandSample z = zero->command({20, 200}, nullptr, 0, &r);
  EXPECT_TRUE(z.fallback);
  EXPECT_EQ(z.u0, 0.0);
  EXPECT_EQ(z.beta_c, 0.0);  // compensation off: zero deflection
}
