// Solver: builds the Ipopt application and the formulation's TNLP once, then solves from each
// measurement with the warm-start policy of warm_start.hpp.
#include "gustguard/nmpc/solver.hpp"

#include <malloc.h>

#include <chrono>

#include "gustguard/nmpc/condensed_ocp.hpp"
#include "gustguard/nmpc/ipopt_clock.hpp"
#include "nlp_adapter.hpp"
#include "solver_impl.hpp"

namespace gustguard::nmpc {
namespace {

SolveStatus to_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return SolveStatus::kSuccess;
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::kAcceptable;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::kMaxIterations;
    case Ipopt::Infeasible_Problem_Detected:
      return SolveStatus::kInfeasible;
    default:
      return SolveStatus::kFailed;
  }
}

}  // namespace

Solver::Solver(const model::Params& p, const SolverOptions& o)
    : options_(o), impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (o.malloc_tuning) {
    // Process-wide: keep freed heap memory instead of trimming it back to the system after every
    // solve, and serve large blocks from the heap instead of fresh mmaps (docs/nmpc.md).
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_TOP_PAD, 1 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
  }
  if (o.ocp.formulation == Formulation::kSingleShooting) {
    s.tnlp = new detail::NlpAdapter<CondensedOcp>(p, o);
  } else {
    s.tnlp = new detail::NlpAdapter<Ocp>(p, o);
  }
  s.app = IpoptApplicationFactory();
  // Never read ./ipopt.opt: every option is set here.
  s.app->Initialize("");
  s.settings = std::make_unique<detail::IpoptSettings>(Ipopt::GetRawPtr(s.app), o);
  plan_.horizon = s.tnlp->ocp().horizon();
  plan_.step_s = o.ocp.step_s;
}

Solver::~Solver() = default;

const Ocp& Solver::ocp() const { return impl_->tnlp->ocp(); }

void Solver::set_model(const model::Params& p) { impl_->tnlp->ocp().set_model(p); }

void Solver::reset() { impl_->warm_next = false; }
bool Solver::next_is_warm() const { return impl_->warm_next; }

double Solver::last_defect() const { return impl_->tnlp->max_defect(); }

const Plan& Solver::solve(const model::State& x0, double wbar, const DisturbanceInput& d) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  detail::TnlpBase& nlp = *s.tnlp;
  Ocp& ocp = nlp.ocp();
  Plan& P = plan_;
  P.wbar = wbar;
  const bool carried = options_.ocp.disturbance.law == DisturbanceLaw::kHold ||
                       options_.ocp.disturbance.law == DisturbanceLaw::kDecay ||
                       options_.ocp.disturbance.law == DisturbanceLaw::kPreview;
  P.w_h = carried ? d.w[0] : 0.0;
  P.w_alpha = carried ? d.w[1] : 0.0;
  P.iterations = 0;
  nlp.clear_result();
  Ipopt::ApplicationReturnStatus rs = Ipopt::Internal_Error;
  bool ran = false;
  if (ocp.set_problem(x0, wbar, d)) {
    const bool warm = options_.warm_start && s.warm_next;
    if (warm) {
      nlp.prepare_warm();
    } else {
      nlp.prepare_cold();
    }
    s.settings->use(detail::start_mode(warm, s.last_iterations, options_.full_warm_iterations));
    nlp.set_deadline(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double, std::milli>(options_.time_limit_ms)),
                     options_.time_limit_ms > 0.0);
    try {
      const detail::QuietIpoptClock quiet(options_.tuned && options_.quiet_ipopt_clock);
      rs = s.solved_once ? s.app->ReOptimizeTNLP(s.tnlp) : s.app->OptimizeTNLP(s.tnlp);
      s.solved_once = true;
      ran = true;
    } catch (...) {
      rs = Ipopt::Internal_Error;
    }
  }
  P.status = ran ? to_status(rs) : SolveStatus::kFailed;
  if (ran && rs == Ipopt::User_Requested_Stop && nlp.timed_out())
    P.status = SolveStatus::kTimeLimit;
  if (ran && nlp.finalized()) {
    // x*_0 is the measurement itself (unscaling x0 ./ W_x would round it).
    P.x[0] = x0;
    nlp.fill(&P);
    P.cost = nlp.objective();
    P.iterations = nlp.iterations();
  } else {
    P.status = SolveStatus::kFailed;
  }
  const TightenedBounds& b = ocp.bounds();
  for (int i = 1; i <= ocp.horizon(); ++i) {
    P.alpha_lo[i - 1] = b.lo(i);
    P.alpha_hi[i - 1] = b.hi(i);
  }
  // A failed solve leaves nothing to shift from: the next one starts cold. A solve stopped by the
  // time limit ends on an iterate that meets the bounds and (single shooting) the dynamics: the
  // next one warm-starts from it (primal only, it took many iterations).
  s.warm_next = P.usable() || P.status == SolveStatus::kTimeLimit;
  s.last_iterations = P.iterations;
  P.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return P;
}

}  // namespace gustguard::nmpc
