// The disturbance-aware prediction (nmpc/disturbance.hpp): the shooting map integrates the
// estimate as the law extrapolates it, the plan meets those dynamics, the exact derivatives still
// pass Ipopt's checker, and without a law the estimate changes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/nmpc/disturbance.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "paper_params.hpp"

namespace gustguard::nmpc {
namespace {

using model::State;

using test::paper_params;

// A state of the open-loop G = 4 m/s gust at t = 0.2 s (pitch ~16 deg, rising).
State gust_state() {
  const model::WingModel m(paper_params());
  const model::Gust g{4.0, 2.0, 0.0};
  State x = State::Zero();
  for (int k = 0; k < 200; ++k) x = model::rk4_step(m, x, 0.0, k * 1e-3, 1e-3, g);
  return x;
}

TEST(Disturbance, HorizonForcingSamplesTheLawAtTheRk4Times) {
  DisturbanceConfig c;
  DisturbanceInput d;
  d.w = {0.5, 300.0};
  std::vector<model::StepForcing> f;
  EXPECT_FALSE(horizon_forcing(c, d, 15, 0.01, 5, &f));  // kNone: nothing to carry
  EXPECT_TRUE(f.empty());
  c.law = DisturbanceLaw::kHold;
  ASSERT_TRUE(horizon_forcing(c, d, 15, 0.01, 5, &f));
  ASSERT_EQ(f.size(), 75u);
  for (const auto& s : f) {
    EXPECT_TRUE(s.has_accel);
    for (const auto& a : s.accel) EXPECT_EQ(a, d.w);
    for (double g : s.gust_mps) EXPECT_EQ(g, 0.0);
  }
  c.law = DisturbanceLaw::kDecay;
  c.decay_s = 0.04;
  ASSERT_TRUE(horizon_forcing(c, d, 15, 0.01, 5, &f));
  // Interval 3, step 2 starts at tau = 0.03 + 2 * 0.002 s; its middle is 1 ms later.
  const model::StepForcing& s = f[3 * 5 + 2];
  EXPECT_DOUBLE_EQ(s.accel[0][1], 300.0 * std::exp(-0.034 / 0.04));
  EXPECT_DOUBLE_EQ(s.accel[1][1], 300.0 * std::exp(-0.035 / 0.04));
  EXPECT_DOUBLE_EQ(s.accel[2][1], 300.0 * std::exp(-0.036 / 0.04));
  EXPECT_DOUBLE_EQ(s.accel[1][0], 0.5 * std::exp(-0.035 / 0.04));
  // The gust preview carries the gust on its own clock, no acceleration.
  c.law = DisturbanceLaw::kGustPreview;
  c.gust = {4.0, 2.0, 0.0};
  d.t_s = 0.2;
  ASSERT_TRUE(horizon_forcing(c, d, 15, 0.01, 5, &f));
  EXPECT_FALSE(f[7].has_accel);
  EXPECT_DOUBLE_EQ(f[7].gust_mps[1], c.gust.velocity(0.2 + 0.01 + 2 * 0.002 + 0.001));
}

// The plan's states follow the disturbed dynamics interval by interval: x*_{i+1} is the model's
// RK4 from x*_i under u*_i with the law's forcing of interval i (hold and decay, both
// formulations).
TEST(Disturbance, PlanMeetsTheDisturbedDynamics) {
  const State x0 = gust_state();
  const model::WingModel m(paper_params());
  for (const DisturbanceLaw law : {DisturbanceLaw::kHold, DisturbanceLaw::kDecay}) {
    for (const Formulation f : {Formulation::kSingleShooting, Formulation::kMultipleShooting}) {
      SolverOptions o;
      o.ocp.formulation = f;
      o.ocp.disturbance.law = law;
      o.ocp.disturbance.decay_s = 0.03;
      Solver s(paper_params(), o);
      DisturbanceInput d;
      d.w = {0.2, 900.0};
      const Plan p = s.solve(x0, 1200.0, d);
      ASSERT_TRUE(p.usable()) << to_string(law) << " " << to_string(f);
      std::vector<model::StepForcing> forcing;
      horizon_forcing(o.ocp.disturbance, d, p.horizon, o.ocp.step_s, o.ocp.rk4_substeps, &forcing);
      double defect = 0.0, effect = 0.0;
      for (int i = 0; i < p.horizon; ++i) {
        const int ns = o.ocp.rk4_substeps;
        const State pred =
            model::rk4_steps(m, p.x[i], p.u[i], o.ocp.step_s / ns, ns, forcing.data() + i * ns);
        const State nominal = model::rk4_steps(m, p.x[i], p.u[i], o.ocp.step_s / ns, ns, nullptr);
        for (int j = 0; j < model::kNx; ++j) {
          defect = std::max(defect, std::fabs(pred[j] - p.x[i + 1][j]) / Ocp::kWx[j]);
        }
        effect = std::max(effect, std::fabs(pred[model::kAlpha] - nominal[model::kAlpha]));
      }
      EXPECT_LE(defect, 1e-8) << to_string(law) << " " << to_string(f);
      // The estimate moves the prediction (900 rad/s^2 over 10 ms is ~0.05 rad of pitch rate).
      EXPECT_GT(effect, 1e-4) << to_string(law) << " " << to_string(f);
    }
  }
}

bool same_plan(const Plan& a, const Plan& b) {
  for (int i = 0; i < a.horizon; ++i) {
    if (std::bit_cast<std::uint64_t>(a.u[i]) != std::bit_cast<std::uint64_t>(b.u[i])) return false;
    for (int j = 0; j < model::kNx; ++j) {
      if (std::bit_cast<std::uint64_t>(a.x[i + 1][j]) !=
          std::bit_cast<std::uint64_t>(b.x[i + 1][j])) {
        return false;
      }
    }
  }
  return a.iterations == b.iterations;
}

// Without a law the estimate is not used: the plan is the nominal one to the bit. With one, a
// disturbance pushing the pitch up makes the plan act against it sooner.
TEST(Disturbance, EstimateMattersOnlyUnderALaw) {
  const State x0 = gust_state();
  SolverOptions o;
  Solver a(paper_params(), o), b(paper_params(), o);
  DisturbanceInput d;
  d.w = {0.0, 1500.0};
  EXPECT_TRUE(same_plan(a.solve(x0, 0.0), b.solve(x0, 0.0, d)));
  o.ocp.disturbance.law = DisturbanceLaw::kHold;
  Solver c(paper_params(), o);
  const Plan nominal = a.solve(x0, 0.0);
  const Plan aware = c.solve(x0, 0.0, d);
  ASSERT_TRUE(aware.usable());
  EXPECT_GT(aware.x[5][model::kAlpha], nominal.x[5][model::kAlpha] + 1e-3);
  EXPECT_FALSE(same_plan(nominal, aware));
  // A non-finite estimate is refused like a non-finite state.
  d.w[1] = std::nan("");
  EXPECT_EQ(c.solve(x0, 0.0, d).status, SolveStatus::kFailed);
}

// Ipopt's derivative checker with the disturbance in the prediction: first and second order,
// the single-shooting default with the held estimate and multiple shooting with the decaying
// one (the exact construction: curvature of the full shooting map).
DerivativeCheck check(DisturbanceLaw law, Formulation f, bool second_order) {
  SolverOptions o;
  o.hessian = second_order ? HessianMode::kExact : HessianMode::kGaussNewton;
  o.ocp.formulation = f;
  o.ocp.hessian_substeps = o.ocp.rk4_substeps;
  o.ocp.disturbance.law = law;
  o.ocp.disturbance.decay_s = 0.05;
  Solver s(paper_params(), o);
  // A moderate estimate: 300 rad/s^2 held drives the single-shooting prediction deep into the
  // soft constraint, where the objective is large enough that Ipopt's forward differences of it
  // (step 1e-8) differ from the exact gradient by ~1.5e-4.
  DisturbanceInput d;
  d.w = {0.1, 100.0};
  return s.check_derivatives(gust_state(), 1200.0, second_order, 1e-4, d);
}

// The checker's cases: the orders checked and how many entries each at least has.
struct CheckCase {
  DisturbanceLaw law;
  Formulation formulation;
  bool first_order, second_order;
  int min_entries;
  const char* name;
};

const CheckCase kCheckCases[] = {
    {DisturbanceLaw::kHold, Formulation::kSingleShooting, true, true, 250, "SingleShootingHold"},
    {DisturbanceLaw::kDecay, Formulation::kMultipleShooting, false, true, 800,
     "MultipleShootingDecay"}};

void PrintTo(const CheckCase& c, std::ostream* os) { *os << c.name; }

class DisturbanceDerivativeChecker : public ::testing::TestWithParam<CheckCase> {};

TEST_P(DisturbanceDerivativeChecker, Passes) {
  const CheckCase& c = GetParam();
  for (bool second : {false, true}) {
    if (!(second ? c.second_order : c.first_order)) continue;
    const DerivativeCheck r = check(c.law, c.formulation, second);
    ASSERT_TRUE(r.ran);
    EXPECT_EQ(r.errors, 0) << r.log;
    EXPECT_GT(r.entries, c.min_entries);
    EXPECT_LT(r.max_rel_error, 1e-4) << r.log;
    std::printf("%s, %s: %d entries, max relative error %.3g (Hessian %.3g)\n", c.name,
                second ? "second order" : "first order", r.entries, r.max_rel_error,
                r.max_rel_error_hessian);
  }
}

INSTANTIATE_TEST_SUITE_P(, DisturbanceDerivativeChecker, ::testing::ValuesIn(kCheckCases),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace gustguard::nmpc
