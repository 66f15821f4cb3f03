#pragma once
// The NMPC's output for one solve: what the worker publishes on the plan topic and what indi
// applies. Fixed-size, so that solving and copying it allocates nothing.
#include <array>

#include "gustguard/model/horizon.hpp"
#include "gustguard/model/types.hpp"

namespace gustguard::nmpc {

using model::kMaxHorizon;  // N must not exceed this

enum class SolveStatus : int {
  kSuccess = 0,        // Ipopt: Solve_Succeeded
  kAcceptable = 1,     // Ipopt: Solved_To_Acceptable_Level
  kMaxIterations = 2,  // iteration limit reached: not usable
  kInfeasible = 3,     // Ipopt says the problem is infeasible (should not happen: pitch is soft)
  kFailed = 4,         // any other Ipopt failure, or a non-finite input
  kNotSolved = 5,      // no solve yet
  kTimeLimit = 6       // SolverOptions::time_limit_ms reached (realtime): not usable
};
inline constexpr SolveStatus kLastSolveStatus = SolveStatus::kTimeLimit;
const char* to_string(SolveStatus s);

struct Plan {
  // Eigen vectors are not zeroed by value-initialising the array that holds them.
  Plan() {
    for (auto& xi : x) xi.setZero();
  }
  long seq = -1;         // plant sample the plan was solved from
  long tick = -1;        // the tick step 0 applies to: the state's (or later, docs/latency.md)
  double t = 0.0;        // [s] simulated time of that sample
  int horizon = 0;       // N
  double step_s = 0.01;  // [s] T / N
  double wbar = 0.0;     // [rad/s^2] residue bound the tightening used
  // The disturbance estimate the prediction carried at tau = 0 [m/s^2, rad/s^2] (zero without a
  // disturbance law, nmpc/disturbance.hpp): indi extrapolates it by the same law to tell the
  // part of its own estimate the plan did not foresee.
  double w_h = 0.0, w_alpha = 0.0;
  // DisturbanceLaw::kPreview: the previewed gust the prediction carried at the start of steps
  // 0 .. preview_steps-1 [m/s] (the decayed estimate after them), so that indi tells what the
  // plan foresaw; preview_steps 0: no fresh preview at the solve (the decay law throughout);
  // -1: a law without a preview.
  int preview_steps = -1;
  std::array<double, kMaxHorizon> preview_gust{};          // [m/s]
  std::array<double, kMaxHorizon> u{};                     // [rad] u*_0 .. u*_{N-1}
  std::array<model::State, kMaxHorizon + 1> x{};           // x*_0 .. x*_N (SI, rad)
  std::array<double, kMaxHorizon> alpha_lo{}, alpha_hi{};  // [rad] bounds at steps 1..N (index i-1)
  std::array<double, kMaxHorizon> slack{};  // [rad] pitch slack at steps 1..N (index i-1)
  SolveStatus status = SolveStatus::kNotSolved;
  int iterations = 0;
  double solve_ms = 0.0;  // [ms] wall time of the solve
  double cost = 0.0;      // objective at the solution
  int source = 0;         // the worker that solved it: 0 primary, 1 standby

  bool usable() const {
    return status == SolveStatus::kSuccess || status == SolveStatus::kAcceptable;
  }
  // The plan j control periods after it was solved (j = 0 is fresh): the input u*_j, the
  // predicted flap deflection one step further x*_{j+1}[beta] (docs/indi.md, "The indi
  // stage"), and the pitch it predicted for the end of that period. j beyond the horizon uses the
  // last step.
  double u_at(int j) const { return u[clamp_u(j)]; }
  double beta_at(int j) const { return x[clamp_u(j) + 1][model::kBeta]; }
  double alpha_at(int j) const { return x[clamp_u(j) + 1][model::kAlpha]; }
  double beta1() const { return beta_at(0); }

 private:
  int clamp_u(int j) const { return j < 0 ? 0 : (j >= horizon ? horizon - 1 : j); }
};

}  // namespace gustguard::nmpc
