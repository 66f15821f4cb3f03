// The wing model against the figures of docs/model.md: open-loop gust responses, the limit cycle,
// the eigenvalues at the origin, and the analytic Jacobians against central differences.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "central_differences.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "paper_params.hpp"

using namespace gustguard::model;
using gustguard::test::expect_jacobians_match;
using gustguard::test::paper_params;

namespace {

struct Response {
  double max_alpha_deg = -1e9, min_alpha_deg = 1e9, max_abs_h_mm = 0;
  double lco_lo_deg = 1e9, lco_hi_deg = -1e9;  // last second
};

Response open_loop(double G, double duration_s, const Params& p) {
  const WingModel m(p);
  const Gust gust{G, 2.0, 0.0};
  State x = State::Zero();
  Response r;
  const long n = std::lround(duration_s / 1e-3);
  for (long i = 0; i <= n; ++i) {
    const double t = i * 1e-3;
    const double a = rad2deg(x[kAlpha]);
    r.max_alpha_deg = std::max(r.max_alpha_deg, a);
    r.min_alpha_deg = std::min(r.min_alpha_deg, a);
    r.max_abs_h_mm = std::max(r.max_abs_h_mm, 1e3 * std::fabs(x[kH]));
    if (t >= duration_s - 1.0 - 1e-9) {
      r.lco_lo_deg = std::min(r.lco_lo_deg, a);
      r.lco_hi_deg = std::max(r.lco_hi_deg, a);
    }
    if (i < n) x = rk4_step(m, x, 0.0, t, 1e-3, gust);
  }
  return r;
}

}  // namespace

struct TableRow {
  double G, max_deg, min_deg, h_mm;
};

class OpenLoopTable : public ::testing::TestWithParam<TableRow> {};

TEST_P(OpenLoopTable, MatchesModelSpec) {
  const TableRow row = GetParam();
  const Response r = open_loop(row.G, 5.0, paper_params());
  EXPECT_NEAR(r.max_alpha_deg, row.max_deg, 0.02);
  EXPECT_NEAR(r.min_alpha_deg, row.min_deg, 0.02);
  EXPECT_NEAR(r.max_abs_h_mm, row.h_mm, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Model, OpenLoopTable,
                         ::testing::Values(TableRow{1, 6.72, -4.39, 8.93},
                                           TableRow{2, 13.10, -5.07, 8.26},
                                           TableRow{3, 18.82, -4.83, 8.62},
                                           TableRow{4, 24.08, -4.50, 9.45}),
                         [](const auto& info) {
                           std::string name = "G";  // (operator+ trips GCC 12's -Wrestrict)
                           name += std::to_string(static_cast<int>(info.param.G));
                           return name;
                         });

TEST(Model, EveryGustSettlesOnTheSameLimitCycle) {
  for (double G : {1.0, 2.0, 3.0, 4.0}) {
    const Response r = open_loop(G, 5.0, paper_params());
    EXPECT_NEAR(r.lco_lo_deg, -4.12, 0.03) << "G = " << G;
    EXPECT_NEAR(r.lco_hi_deg, 5.52, 0.03) << "G = " << G;
  }
  const Response settled = open_loop(4.0, 30.0, paper_params());
  EXPECT_NEAR(settled.lco_lo_deg, -4.11, 0.02);
  EXPECT_NEAR(settled.lco_hi_deg, 5.50, 0.02);
}

TEST(Model, EigenvaluesAtTheOrigin) {
  const WingModel m(paper_params());
  StateJacobian A;
  InputJacobian B;
  m.derivative(State::Zero(), 0.0, 0.0, &A, &B);
  Eigen::EigenSolver<StateJacobian> es(A);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + 5);
  auto near = [&](std::complex<double> want) {
    return std::any_of(ev.begin(), ev.end(),
                       [&](std::complex<double> e) { return std::abs(e - want) < 1e-3; });
  };
  EXPECT_TRUE(near({-1.714, 13.787}));
  EXPECT_TRUE(near({-1.714, -13.787}));
  EXPECT_TRUE(near({-0.338, 11.670}));
  EXPECT_TRUE(near({-0.338, -11.670}));
  EXPECT_TRUE(near({-60.0, 0.0}));
}

// The wing's derivative under a gust of `gw` [m/s], as a map of state and input.
gustguard::test::StateMap derivative_map(const WingModel& m, double gw) {
  return [&m, gw](const State& y, double v, StateJacobian* A, InputJacobian* B) {
    return A ? m.derivative(y, v, gw, A, B) : m.derivative(y, v, gw);
  };
}

TEST(Model, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const GustCoupling c : {GustCoupling::kPaper, GustCoupling::kAeroOnly}) {
    Params p = paper_params();
    p.gust_coupling = c;
    const WingModel m(p);
    for (int k = 0; k < 50; ++k) {
      State x;
      x << 0.02 * uni(rng), 0.4 * uni(rng), 0.3 * uni(rng), 5.0 * uni(rng), 0.17 * uni(rng);
      const double u = 0.17 * uni(rng);
      expect_jacobians_match(derivative_map(m, 0.0), x, u, "nominal model");
      expect_jacobians_match(derivative_map(m, 4.0 * (uni(rng) + 1.0) / 2.0), x, u,
                             "with the gust");
    }
  }
}

TEST(Model, InputAffineSplitReproducesTheAccelerations) {
  const WingModel m(paper_params());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    State x;
    x << 0.02 * uni(rng), 0.3 * uni(rng), 0.3 * uni(rng), 3.0 * uni(rng), 0.17 * uni(rng);
    const Eigen::Vector2d acc = m.accel(x, 0.0);
    const Eigen::Vector2d split = m.f_accel(x) + m.g_accel() * x[kBeta];
    EXPECT_NEAR((acc - split).norm(), 0.0, 1e-9 * (1.0 + acc.norm()));
  }
  // docs/model.md, "Input-affine form": the flap moves alpha'' by about -24.6 rad/s^2 per rad.
  EXPECT_NEAR(m.g_accel()[1], -24.6, 0.1);
}

TEST(Model, AeroOnlyCouplingKeepsTheRestoringMomentAtAlpha) {
  Params p = paper_params();
  p.gust_coupling = GustCoupling::kAeroOnly;
  const Response ph = open_loop(4.0, 2.0, p);
  const Response pp = open_loop(4.0, 2.0, paper_params());
  // Different readings give different responses; both stay finite.
  EXPECT_TRUE(std::isfinite(ph.max_alpha_deg));
  EXPECT_GT(std::fabs(ph.max_alpha_deg - pp.max_alpha_deg), 0.1);
}

TEST(Model, SmallOffsetDecaysUnderRk4) {
  // RK4 at 1 ms keeps the unforced, slightly displaced wing decaying toward the stable origin
  // (the LCO is hard-excited; a small offset decays, the slowest mode as exp(-0.338 t)).
  const WingModel m(paper_params());
  State x = State::Zero();
  x[kAlpha] = deg2rad(0.5);
  const Gust none{0.0, 2.0, 0.0};
  for (int i = 0; i < 10000; ++i) x = rk4_step(m, x, 0.0, i * 1e-3, 1e-3, none);
  EXPECT_LT(std::fabs(x[kAlpha]), deg2rad(0.5) * 0.1);
}
