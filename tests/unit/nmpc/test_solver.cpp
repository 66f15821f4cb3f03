// The NMPC solver on states of the open-loop G = 4 m/s response (gust, then the LCO): it
// converges, its plan meets the input bounds exactly, the dynamics to 1e-8 and the tightened
// pitch bounds up to its slack; derivatives pass Ipopt's checker; an infeasible start gives slack.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/ipopt_clock.hpp"
#include "gustguard/nmpc/ocp.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "paper_params.hpp"

namespace gustguard::nmpc {
namespace {

using model::deg2rad;
using model::State;

using test::paper_params;

// States of the open-loop response (beta_c = 0) every `every_ms`, from 0 to `end_s`.
std::vector<State> open_loop_states(double end_s, int every_ms) {
  const model::WingModel plant(paper_params());
  const model::Gust g{4.0, 2.0, 0.0};
  std::vector<State> out;
  State x = State::Zero();
  const int steps = static_cast<int>(std::lround(end_s / 0.001));
  for (int k = 0; k <= steps; ++k) {
    if (k % every_ms == 0) out.push_back(x);
    x = model::rk4_step(plant, x, 0.0, k * 0.001, 0.001, g);
  }
  return out;
}

// The shooting map from a plan's own state and input, outside the Ocp and its scaling: the
// model's integrator with no gust over one 10 ms interval.
State shoot(const model::WingModel& m, const State& x, double u, int substeps) {
  return model::rk4_steps(m, x, u, 0.01 / substeps, substeps, nullptr);
}

// Checks everything a usable plan promises. Returns the largest scaled defect.
double check_plan(const Plan& p, const State& x0, const SolverOptions& o, const char* what) {
  const model::WingModel m(paper_params());
  const double bmax = paper_params().beta_max;
  EXPECT_TRUE(p.usable()) << what << ": status " << to_string(p.status);
  EXPECT_EQ(p.horizon, o.ocp.horizon);
  for (int j = 0; j < model::kNx; ++j) EXPECT_EQ(p.x[0][j], x0[j]) << what;
  double defect = 0.0;
  for (int i = 0; i < p.horizon; ++i) {
    EXPECT_LE(std::fabs(p.u[i]), bmax) << what << " u step " << i;  // exactly, no tolerance
    EXPECT_LE(std::fabs(p.x[i + 1][model::kBeta]), bmax) << what << " beta step " << i + 1;
    const State pred = shoot(m, p.x[i], p.u[i], o.ocp.rk4_substeps);
    for (int j = 0; j < model::kNx; ++j) {
      defect = std::max(defect, std::fabs(pred[j] - p.x[i + 1][j]) / Ocp::kWx[j]);
    }
    const double a = p.x[i + 1][model::kAlpha], s = p.slack[i];
    EXPECT_GE(s, 0.0) << what;
    EXPECT_LE(a, p.alpha_hi[i] + s + 1e-8) << what << " step " << i + 1;
    EXPECT_GE(a, p.alpha_lo[i] - s - 1e-8) << what << " step " << i + 1;
  }
  EXPECT_LE(defect, 1e-8) << what;
  EXPECT_NEAR(p.beta1(), p.x[1][model::kBeta], 0.0);
  return defect;
}

// The solver's configurations, formulation by Hessian: each must converge along the open loop,
// warm and cold alike.
struct SolverConfig {
  Formulation formulation;
  HessianMode hessian;
  const char* name;
};
const SolverConfig kSolverGrid[] = {
    {Formulation::kMultipleShooting, HessianMode::kExact, "MultipleShootingExactHessian"},
    {Formulation::kMultipleShooting, HessianMode::kGaussNewton, "MultipleShootingGaussNewton"},
    {Formulation::kSingleShooting, HessianMode::kExact, "SingleShootingExactHessian"},
    {Formulation::kSingleShooting, HessianMode::kGaussNewton, "SingleShootingGaussNewton"}};

// Its name in the test's name (CTest's too), not its bytes.
void PrintTo(const SolverConfig& c, std::ostream* os) { *os << c.name; }

class NmpcGrid : public ::testing::TestWithParam<SolverConfig> {};

TEST_P(NmpcGrid, ConvergesAlongTheOpenLoopLcoWarmAndCold) {
  SolverOptions o;
  o.hessian = GetParam().hessian;
  o.ocp.formulation = GetParam().formulation;
  o.tolerance = 1e-9;  // so that "the same solution" can be checked tightly
  // Tol 1e-9 is not always reached; an exit at the acceptable level must still mean 1e-8.
  o.ipopt_options = {"acceptable_tol 1e-8"};
  Solver warm(paper_params(), o);
  SolverOptions oc = o;
  oc.warm_start = false;
  Solver cold(paper_params(), oc);
  // Every 20 ms over the gust and the first LCO periods (peak ~24 deg: outside +/-20 deg).
  const std::vector<State> xs = open_loop_states(1.5, 20);
  double worst_defect = 0.0, worst_du = 0.0;
  int warm_solves = 0;
  for (const State& x : xs) {
    const bool was_warm = warm.next_is_warm();
    const Plan pw = warm.solve(x, 0.0);
    worst_defect = std::max(worst_defect, check_plan(pw, x, o, "warm"));
    const Plan pc = cold.solve(x, 0.0);
    check_plan(pc, x, oc, "cold");
    if (was_warm) ++warm_solves;
    if (pw.usable() && pc.usable()) {
      for (int i = 0; i < pw.horizon; ++i)
        worst_du = std::max(worst_du, std::fabs(pw.u[i] - pc.u[i]));
      EXPECT_NEAR(pw.cost, pc.cost, 1e-5 * std::max(1.0, std::fabs(pc.cost)));
    }
  }
  EXPECT_GE(warm_solves, static_cast<int>(xs.size()) - 1);
  // Warm and cold reach the same solution: 2e-4 rad = 0.01 deg. The input is weakly determined
  // (the flap has little authority and Q_u is small); exits at the default acceptable level
  // (1e-4) differed by up to 5e-4 rad, at 1e-8 they differ by ~1e-5 rad or less.
  EXPECT_LE(worst_du, 2e-4);
  std::printf("max defect %.3g, max |u_warm - u_cold| %.3g rad\n", worst_defect, worst_du);
}

INSTANTIATE_TEST_SUITE_P(, NmpcGrid, ::testing::ValuesIn(kSolverGrid),
                         [](const auto& info) { return std::string(info.param.name); });

// The two formulations pose the same problem: from the same states (gust, LCO, an infeasible
// start, tightened bounds) they give the same plan to solver tolerance.
TEST(Nmpc, SingleAndMultipleShootingGiveTheSamePlan) {
  SolverOptions ms;
  ms.ocp.formulation = Formulation::kMultipleShooting;
  ms.tolerance = 1e-9;
  // No exits at the acceptable level (1e-4): both must reach 1e-8 at least.
  ms.ipopt_options = {"acceptable_tol 1e-8"};
  SolverOptions ss = ms;
  ss.ocp.formulation = Formulation::kSingleShooting;
  Solver a(paper_params(), ms), b(paper_params(), ss);
  std::vector<State> xs = open_loop_states(1.5, 20);
  State far = State::Zero();
  far[model::kAlpha] = deg2rad(35.0);
  xs.push_back(far);
  double worst_du = 0.0, worst_dx = 0.0, worst_ds = 0.0;
  int ties = 0;
  for (double wbar : {0.0, 1200.0}) {
    for (const State& x : xs) {
      const Plan pa = a.solve(x, wbar);
      const Plan pb = b.solve(x, wbar);
      check_plan(pa, x, ms, "multiple shooting");
      check_plan(pb, x, ss, "single shooting");
      if (!pa.usable() || !pb.usable()) continue;
      EXPECT_NEAR(pa.cost, pb.cost, 1e-5 * std::max(1.0, std::fabs(pa.cost)));
      // The NLP is not convex: at the gust peak with the tightest bounds, two bang-bang
      // switching times can give local optima whose costs differ by a few 1e-6 (relative). Such
      // a tie (same cost, inputs apart) is allowed once; the plans are compared everywhere else.
      double du = 0.0;
      for (int i = 0; i < pa.horizon; ++i) du = std::max(du, std::fabs(pa.u[i] - pb.u[i]));
      if (du > 2e-4) {
        ++ties;
        std::printf(
            "tie: wbar %g, alpha0 %.4f rad, costs %.8g (multiple) %.8g (single), "
            "max |du| %.3g rad\n",
            wbar, x[model::kAlpha], pa.cost, pb.cost, du);
        continue;
      }
      for (int i = 0; i < pa.horizon; ++i) {
        worst_du = std::max(worst_du, std::fabs(pa.u[i] - pb.u[i]));
        worst_ds = std::max(worst_ds, std::fabs(pa.slack[i] - pb.slack[i]));
        EXPECT_EQ(pa.alpha_hi[i], pb.alpha_hi[i]);
        for (int j = 0; j < model::kNx; ++j) {
          worst_dx = std::max(worst_dx, std::fabs(pa.x[i + 1][j] - pb.x[i + 1][j]) / Ocp::kWx[j]);
        }
      }
    }
  }
  // Same bound as warm against cold above (measured: 3e-6 rad, 4e-6 scaled, 1e-8 rad).
  EXPECT_LE(ties, 1);
  EXPECT_LE(worst_du, 2e-4);
  EXPECT_LE(worst_dx, 1e-4);
  EXPECT_LE(worst_ds, 1e-5);
  std::printf("max |u_ms - u_ss| %.3g rad, |x~_ms - x~_ss| %.3g, |s_ms - s_ss| %.3g rad\n",
              worst_du, worst_dx, worst_ds);
}

TEST(Nmpc, TightenedBoundsAreInThePlanAndRespectedUpToSlack) {
  SolverOptions o;
  Solver s(paper_params(), o);
  const std::vector<State> xs = open_loop_states(0.6, 50);
  for (const State& x : xs) {
    const Plan& p = s.solve(x, 1200.0);
    EXPECT_NEAR(p.alpha_hi[1], deg2rad(5.0), 1e-12);  // step 2 at wbar 1200: the margin
    EXPECT_LT(p.alpha_hi[0], deg2rad(20.0));
    check_plan(p, x, o, "wbar 1200");
  }
}

// The largest slack of a plan, and whether the pitch sits on its relaxed bound there.
double max_slack(const Plan& p, bool* on_bound) {
  int k = 0;
  for (int i = 1; i < p.horizon; ++i) {
    if (p.slack[i] > p.slack[k]) k = i;
  }
  const double a = p.x[k + 1][model::kAlpha];
  *on_bound = std::fabs(a - p.alpha_hi[k] - p.slack[k]) < 1e-6 ||
              std::fabs(p.alpha_lo[k] - a - p.slack[k]) < 1e-6;
  return p.slack[k];
}

TEST(Nmpc, InfeasibleStartReturnsAPlanWithSlack) {
  SolverOptions o;
  Solver s(paper_params(), o);
  State x = State::Zero();
  // Far outside +/-20 deg. The stiffening spring swings the pitch back through zero within
  // 10 ms and up again to ~31 deg; the flap (about 4 rad/s^2) cannot prevent either.
  x[model::kAlpha] = deg2rad(35.0);
  const Plan& p = s.solve(x, 0.0);
  check_plan(p, x, o, "35 deg");
  bool on_bound = false;
  EXPECT_GT(max_slack(p, &on_bound), deg2rad(5.0));
  EXPECT_TRUE(on_bound);
  // The same start with the tightest bounds (+/-5 deg everywhere).
  const Plan& q = s.solve(x, 1e6);
  check_plan(q, x, o, "35 deg, wbar 1e6");
  EXPECT_GT(max_slack(q, &on_bound), deg2rad(20.0));
  EXPECT_TRUE(on_bound);
}

TEST(Nmpc, NonFiniteInputIsAFailedPlanAndTheNextSolveIsCold) {
  SolverOptions o;
  Solver s(paper_params(), o);
  EXPECT_TRUE(s.solve(State::Zero(), 0.0).usable());
  EXPECT_TRUE(s.next_is_warm());
  State bad = State::Zero();
  bad[model::kH] = std::nan("");
  EXPECT_EQ(s.solve(bad, 0.0).status, SolveStatus::kFailed);
  EXPECT_FALSE(s.next_is_warm());
  EXPECT_EQ(s.solve(State::Zero(), std::nan("")).status, SolveStatus::kFailed);
  const Plan& p = s.solve(State::Zero(), 0.0);
  check_plan(p, State::Zero(), o, "after failure");
}

// Ipopt's derivative checker at a state on the LCO (non-zero multipliers and curvature).
DerivativeCheck check_at_lco(HessianMode mode, bool second_order,
                             Formulation f = Formulation::kMultipleShooting) {
  SolverOptions o;
  o.hessian = mode;
  o.ocp.formulation = f;
  // The exact construction: curvature of the full shooting map (single shooting defaults to
  // a one-substep map for its curvature, an approximation the checker would flag).
  o.ocp.hessian_substeps = o.ocp.rk4_substeps;
  Solver s(paper_params(), o);
  const std::vector<State> xs = open_loop_states(0.3, 300);  // t = 0.3 s: pitch ~22 deg
  return s.check_derivatives(xs.back(), 1200.0, second_order);
}

// Ipopt's checker on each formulation: first order on the Gauss-Newton solver (its Jacobians and
// gradient), second order on the exact Hessian. min_entries: the entries it must have printed and
// this test parsed (single shooting first order: 30 gradient and 270 Jacobian entries).
struct CheckConfig {
  Formulation formulation;
  bool second_order;
  int min_entries;
  const char* name;
};
const CheckConfig kCheckGrid[] = {
    {Formulation::kMultipleShooting, false, 500, "MultipleShootingFirstOrder"},
    {Formulation::kMultipleShooting, true, 800, "MultipleShootingSecondOrderExactHessian"},
    {Formulation::kSingleShooting, false, 250, "SingleShootingFirstOrder"},
    {Formulation::kSingleShooting, true, 300, "SingleShootingSecondOrderExactHessian"}};

void PrintTo(const CheckConfig& c, std::ostream* os) { *os << c.name; }

class NmpcDerivativeChecker : public ::testing::TestWithParam<CheckConfig> {};

TEST_P(NmpcDerivativeChecker, PassesAtAStateOnTheLco) {
  const CheckConfig& c = GetParam();
  const DerivativeCheck r =
      check_at_lco(c.second_order ? HessianMode::kExact : HessianMode::kGaussNewton, c.second_order,
                   c.formulation);
  ASSERT_TRUE(r.ran);
  EXPECT_EQ(r.errors, 0) << r.log;
  EXPECT_GT(r.entries, c.min_entries);
  std::printf("%s: %d entries, max relative error %.3g, Hessian entries %.3g\n", c.name, r.entries,
              r.max_rel_error, r.max_rel_error_hessian);
  EXPECT_LT(r.max_rel_error, 1e-4) << r.log;
  if (c.second_order) {
    EXPECT_LT(r.max_rel_error_hessian, 1e-4) << r.log;
  }
}

INSTANTIATE_TEST_SUITE_P(, NmpcDerivativeChecker, ::testing::ValuesIn(kCheckGrid),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace gustguard::nmpc

namespace gustguard::nmpc {
namespace {

double rusage_s(const rusage& r) {
  return r.ru_utime.tv_sec + 1e-6 * r.ru_utime.tv_usec + r.ru_stime.tv_sec +
         1e-6 * r.ru_stime.tv_usec;
}

// ipopt_clock.cpp answers Ipopt's getrusage calls from the monotonic clock during a solve: the
// plans must not change, the calls must be answered there, and every call outside a solve must
// still get the kernel's answer (the process's CPU time, not the time since boot).
TEST(Nmpc, QuietIpoptClockChangesNoPlanAndOnlyCallsInsideASolve) {
  SolverOptions quiet_o, kernel_o;
  kernel_o.quiet_ipopt_clock = false;
  Solver quiet(paper_params(), quiet_o), kernel(paper_params(), kernel_o);
  const long before = detail::quiet_rusage_calls();
  for (const State& x : open_loop_states(0.3, 30)) {
    const Plan& a = quiet.solve(x, 1200.0);
    const Plan& b = kernel.solve(x, 1200.0);
    ASSERT_TRUE(a.usable());
    EXPECT_EQ(a.iterations, b.iterations);
    for (int i = 0; i < a.horizon; ++i) EXPECT_EQ(a.u[i], b.u[i]) << "step " << i;
  }
  const long during_quiet = detail::quiet_rusage_calls() - before;
  EXPECT_GT(during_quiet, 100);  // Ipopt 3.11: about a hundred per iteration
  // The kernel-clock solver's calls went to the kernel: only the quiet solver's were counted.
  const long after_quiet = detail::quiet_rusage_calls();
  kernel.solve(State::Zero(), 0.0);
  EXPECT_EQ(detail::quiet_rusage_calls(), after_quiet);

  rusage r{};
  ASSERT_EQ(getrusage(RUSAGE_SELF, &r), 0);
  timespec cpu{}, mono{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  const double cpu_s = cpu.tv_sec + 1e-9 * cpu.tv_nsec;
  // The kernel's answer: at most the process CPU time read just after (rusage rounds to us and
  // lags the scheduler's accounting by at most a tick).
  EXPECT_LE(rusage_s(r), cpu_s + 0.02);
  EXPECT_GT(rusage_s(r), 0.0);
  EXPECT_EQ(detail::quiet_rusage_calls(), after_quiet);
  {
    const detail::QuietIpoptClock scope(true);
    rusage q{};
    ASSERT_EQ(getrusage(RUSAGE_SELF, &q), 0);
    EXPECT_NEAR(q.ru_utime.tv_sec + 1e-6 * q.ru_utime.tv_usec, mono.tv_sec + 1e-9 * mono.tv_nsec,
                1.0);
    EXPECT_EQ(q.ru_stime.tv_sec, 0);
    // RUSAGE_CHILDREN is never answered from the clock.
    ASSERT_EQ(getrusage(RUSAGE_CHILDREN, &q), 0);
    EXPECT_EQ(detail::quiet_rusage_calls(), after_quiet + 1);
  }
}

}  // namespace
}  // namespace gustguard::nmpc

namespace gustguard::nmpc {
namespace {

// The realtime worker's solve budget: a solve that cannot finish in time ends with status
// time_limit (unusable, inputs within their bounds), and the next solve warm-starts from its
// iterate. (How late after the budget it stops is a benchmark figure, not asserted here.)
TEST(Nmpc, TimeLimitStopsASolveAndTheNextOneWarmStarts) {
  SolverOptions o;
  o.time_limit_ms = 0.3;  // about one iteration: a cold gust-peak solve takes ten or more
  Solver s(paper_params(), o);
  const std::vector<State> xs = open_loop_states(0.3, 10);
  const State& peak = xs[25];  // t = 0.25 s, in the gust
  const Plan& p = s.solve(peak, 1200.0);
  EXPECT_EQ(p.status, SolveStatus::kTimeLimit) << to_string(p.status);
  EXPECT_FALSE(p.usable());
  EXPECT_TRUE(s.next_is_warm());
  // The inputs it stopped on are within their bounds.
  for (int i = 0; i < p.horizon; ++i) EXPECT_LE(std::fabs(p.u[i]), deg2rad(10.0) + 1e-9);

  SolverOptions free = o;
  free.time_limit_ms = 0.0;
  Solver f(paper_params(), free);
  const Plan& q = f.solve(peak, 1200.0);
  ASSERT_TRUE(q.usable());
  EXPECT_NE(q.status, SolveStatus::kTimeLimit);
}

}  // namespace
}  // namespace gustguard::nmpc
