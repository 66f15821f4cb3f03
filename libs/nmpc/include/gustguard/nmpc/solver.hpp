#pragma once
// The NMPC solver: the NLP of ocp.hpp on Ipopt, built once, solved every control period.
//
// Everything is sized at construction (the Ipopt application, the TNLP and every buffer); a
// solve copies into those buffers and allocates nothing in this code except on a switch of start
// mode (Ipopt's option list copies strings; Ipopt 3.11 itself allocates internally per solve).
// Successive solves warm-start from the previous solution shifted one step, states re-simulated
// from the new measurement, with the shifted multipliers after an easy solve and Ipopt's own
// otherwise; the first solve and the one after a failure start cold. solve() never throws:
// failures are a status in the plan.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/ocp.hpp"
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::nmpc {

struct SolverOptions {
  OcpConfig ocp;
  HessianMode hessian = HessianMode::kExact;
  int max_iterations = 50;  // Ipopt max_iter
  // [ms] stop a solve after this long (wall time, checked once per iteration), status
  // kTimeLimit (0: no limit). The realtime worker sets it (realtime.solve_budget_ms).
  double time_limit_ms = 0.0;
  double tolerance = 1.0e-6;  // Ipopt tol
  bool warm_start = true;     // false: every solve starts cold
  // Warm start: re-simulate the shifted states from the new measurement under the shifted
  // inputs (true), or keep the shifted states as they are (false).
  bool warm_rollout = true;
  // Warm start with the shifted multipliers as well only if the previous solve took at most this
  // many iterations; otherwise the shifted primal point alone (docs/nmpc.md).
  int full_warm_iterations = 5;
  // Set glibc's trim and mmap thresholds at construction (process-wide; docs/nmpc.md).
  bool malloc_tuning = false;
  // Answer Ipopt's getrusage timing calls from the monotonic clock during a solve instead of the
  // kernel (ipopt_clock.cpp; docs/nmpc.md "Ipopt's clock"). Tuned solvers only.
  bool quiet_ipopt_clock = true;
  // false: Ipopt's defaults except for silence and the option file (the benchmark's baseline).
  bool tuned = true;
  // Extra Ipopt options "name value", applied last (experiments; empty in production).
  std::vector<std::string> ipopt_options;
  // Extra Ipopt options for the primal-only warm start alone, applied after ipopt_options.
  std::vector<std::string> primal_options;
};

// What Ipopt's derivative checker reported.
struct DerivativeCheck {
  bool ran = false;
  int errors = -1;                    // entries beyond derivative_test_tol, as Ipopt counts them
  int entries = 0;                    // entries printed and parsed
  double max_rel_error = -1;          // largest relative error Ipopt printed
  double max_rel_error_hessian = -1;  // the same over the second-derivative entries only
  std::string log;                    // the checker's output
};

class Solver {
 public:
  Solver(const model::Params& p, const SolverOptions& o);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Solves from the measured state x0 with residue bound wbar [rad/s^2] (0: nominal bounds) and,
  // under a disturbance law (OcpConfig::disturbance), the disturbance estimate d. The returned
  // plan stays valid until the next call; seq, tick and t are left to the caller.
  const Plan& solve(const model::State& x0, double wbar, const DisturbanceInput& d = {});
  const Plan& plan() const { return plan_; }
  // The next solve starts cold.
  void reset();
  bool next_is_warm() const;

  const SolverOptions& options() const { return options_; }
  const Ocp& ocp() const;
  // The next solves predict with these parameters (Ocp::set_model); the warm start stays.
  void set_model(const model::Params& p);
  // Largest |shooting defect| of the last solution, in scaled units (x ./ W_x).
  double last_defect() const;

  // Runs Ipopt's derivative checker at the cold initial guess from x0 (first order, and second
  // order unless the Hessian is quasi-Newton), with point_perturbation_radius = 0. Uses its own
  // Ipopt application; for tests.
  DerivativeCheck check_derivatives(const model::State& x0, double wbar, bool second_order,
                                    double tolerance = 1.0e-4, const DisturbanceInput& d = {});

 private:
  struct Impl;
  SolverOptions options_;
  std::unique_ptr<Impl> impl_;
  Plan plan_;
};

}  // namespace gustguard::nmpc
