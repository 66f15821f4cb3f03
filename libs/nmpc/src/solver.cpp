#include "gustguard/nmpc/solver.hpp"

#include <malloc.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "gustguard/nmpc/condensed_ocp.hpp"
#include "gustguard/nmpc/ipopt_clock.hpp"

namespace gustguard::nmpc {

using Ipopt::Index;
using Ipopt::Number;
using model::kNx;

namespace {

// What the solver needs of either formulation's TNLP adapter: the starting point (cold guess or
// shifted previous solution), the result, and the plan filled from the solution.
class TnlpBase : public Ipopt::TNLP {
 public:
  virtual Ocp& ocp() = 0;
  virtual void prepare_cold() = 0;
  virtual void prepare_warm() = 0;
  // u*, x*_1..N and the slacks of the last solution (x*_0 is set by the caller).
  virtual void fill(Plan* P) = 0;
  // Largest |shooting defect| of the last solution in scaled units.
  virtual double max_defect() = 0;

  Ipopt::SolverReturn status() const { return status_; }
  int iterations() const { return iterations_; }
  double objective() const { return objective_; }
  bool finalized() const { return finalized_; }
  void clear_result() {
    finalized_ = false;
    iterations_ = 0;
    timed_out_ = false;
  }
  // The solve budget (SolverOptions::time_limit_ms): Ipopt 3.11's max_cpu_time counts from the
  // first OptimizeTNLP, not from each ReOptimizeTNLP, so the limit is checked here, once per
  // iteration, against the wall clock; stopping returns User_Requested_Stop.
  void set_deadline(std::chrono::steady_clock::time_point d, bool on) {
    deadline_ = d;
    deadline_on_ = on;
  }
  bool timed_out() const { return timed_out_; }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (deadline_on_ && std::chrono::steady_clock::now() >= deadline_) {
      timed_out_ = true;
      return false;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* zl,
                         const Number* zu, Index m, const Number*, const Number* lambda, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    objective_ = obj;
    std::copy(x, x + n, sol_.x.begin());
    std::copy(zl, zl + n, sol_.zl.begin());
    std::copy(zu, zu + n, sol_.zu.begin());
    std::copy(lambda, lambda + m, sol_.lam.begin());
    finalized_ = true;
  }

 protected:
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  int iterations_ = 0;
  double objective_ = 0.0;
  // A primal-dual point: the variables, their bound multipliers, the constraint multipliers.
  struct Point {
    std::vector<double> x, zl, zu, lam;
  };
  void size_points(int n, int m) {
    for (Point* p : {&start_, &sol_}) {
      p->x.assign(n, 0.0);
      p->zl.assign(n, 0.0);
      p->zu.assign(n, 0.0);
      p->lam.assign(m, 0.0);
    }
  }
  // get_starting_point's multipliers from start_; false (Ipopt then makes its own) when there
  // are none to warm-start from.
  bool start_multipliers(Index n, bool init_z, Number* zl, Number* zu, Index m, bool init_lambda,
                         Number* lambda) const {
    if ((init_z || init_lambda) && !have_multipliers_) return false;
    if (init_z) {
      std::copy(start_.zl.begin(), start_.zl.begin() + n, zl);
      std::copy(start_.zu.begin(), start_.zu.begin() + n, zu);
    }
    if (init_lambda) std::copy(start_.lam.begin(), start_.lam.begin() + m, lambda);
    return true;
  }

  Point start_;  // starting point of the next solve
  Point sol_;    // last solution
  bool have_multipliers_ = false;
  bool finalized_ = false;
  bool timed_out_ = false, deadline_on_ = false;
  std::chrono::steady_clock::time_point deadline_{};
};

// Multiple shooting: forwards to the Ocp and keeps the solution and its multipliers for the next
// warm start.
class NmpcTnlp final : public TnlpBase {
 public:
  NmpcTnlp(const model::Params& p, const SolverOptions& o)
      : ocp_(p, o.ocp), mode_(o.hessian), rollout_(o.warm_rollout) {
    size_points(ocp_.n(), ocp_.m());
  }

  Ocp& ocp() override { return ocp_; }

  // Starting point for the next solve.
  void prepare_cold() override {
    ocp_.initial_guess(start_.x.data());
    have_multipliers_ = false;
  }
  // The previous solution shifted one step: stage i takes stage i+1's values; the last stage
  // repeats the last input and simulates the terminal state. Multipliers shift the same way.
  void prepare_warm() override {
    const int N = ocp_.horizon(), S = Ocp::kStage;
    std::copy(sol_.x.begin() + S, sol_.x.begin() + S * N, start_.x.begin());
    std::copy(sol_.x.begin() + S * N, sol_.x.begin() + S * N + kNx, start_.x.begin() + S * (N - 1));
    start_.x[ocp_.iu(N - 1)] = sol_.x[ocp_.iu(N - 1)];
    model::State xn;
    ocp_.shoot(ocp_.state(sol_.x.data(), N), ocp_.input(sol_.x.data(), N - 1), &xn, nullptr,
               nullptr);
    for (int j = 0; j < kNx; ++j) start_.x[ocp_.ix(N) + j] = xn[j] / Ocp::kWx[j];
    shift_slacks(sol_.x, &start_.x);
    if (rollout_) {
      // States re-simulated from the new measurement under the shifted inputs: the starting
      // point then meets the dynamics, and only the slacks need to follow the pitch.
      model::State x = ocp_.x0();
      for (int i = 0; i < N; ++i) {
        model::State xn;
        ocp_.shoot(x, ocp_.input(start_.x.data(), i), &xn, nullptr, nullptr);
        x = xn;
        for (int j = 0; j < kNx; ++j) start_.x[ocp_.ix(i + 1) + j] = x[j] / Ocp::kWx[j];
        const double a = x[model::kAlpha];
        const TightenedBounds& b = ocp_.bounds();
        start_.x[ocp_.is(i + 1)] = std::max({0.0, a - b.hi(i + 1), b.lo(i + 1) - a});
      }
    }
    for (auto [src, dst] : {std::pair{&sol_.zl, &start_.zl}, std::pair{&sol_.zu, &start_.zu}}) {
      std::copy(src->begin() + S, src->begin() + S * N + kNx, dst->begin());
      (*dst)[ocp_.iu(N - 1)] = (*src)[ocp_.iu(N - 1)];
      std::copy(src->begin() + S * N, src->begin() + S * N + kNx, dst->begin() + S * N);
      shift_slacks(*src, dst);
    }
    std::copy(sol_.lam.begin() + kNx, sol_.lam.begin() + kNx * N, start_.lam.begin());
    std::copy(sol_.lam.begin() + kNx * (N - 1), sol_.lam.begin() + kNx * N,
              start_.lam.begin() + kNx * (N - 1));
    const int p = kNx * N;
    std::copy(sol_.lam.begin() + p + 2, sol_.lam.end(), start_.lam.begin() + p);
    std::copy(sol_.lam.end() - 2, sol_.lam.end(), start_.lam.end() - 2);
    have_multipliers_ = true;
  }

  void fill(Plan* P) override {
    const int N = ocp_.horizon();
    for (int i = 1; i <= N; ++i) P->x[i] = ocp_.state(sol_.x.data(), i);
    for (int i = 0; i < N; ++i) P->u[i] = ocp_.input(sol_.x.data(), i);
    for (int i = 1; i <= N; ++i) P->slack[i - 1] = sol_.x[ocp_.is(i)];
  }
  double max_defect() override { return ocp_.max_defect(sol_.x.data()); }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = ocp_.n();
    m = ocp_.m();
    nnz_jac = ocp_.nnz_jacobian();
    nnz_h = ocp_.nnz_hessian(mode_);
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    ocp_.variable_bounds(xl, xu);
    ocp_.constraint_bounds(gl, gu);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) {
      std::copy(start_.x.begin(), start_.x.end(), x);
      // The measurement replaces the shifted first state (a fixed variable).
      for (int j = 0; j < kNx; ++j) x[ocp_.ix(0) + j] = ocp_.x0()[j] / Ocp::kWx[j];
    }
    return start_multipliers(n, init_z, zl, zu, m, init_lambda, lambda);
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = ocp_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    ocp_.objective_gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    if (new_x) ocp_.invalidate();
    ocp_.constraints(x, g);
    return std::all_of(g, g + m, [](double v) { return std::isfinite(v); });
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* irow, Index* jcol,
                  Number* values) override {
    if (values == nullptr) {
      ocp_.jacobian_structure(irow, jcol);
      return true;
    }
    if (new_x) ocp_.invalidate();
    ocp_.jacobian(x, values);
    return std::all_of(values, values + nele, [](double v) { return std::isfinite(v); });
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* irow, Index* jcol, Number* values) override {
    if (values == nullptr) {
      ocp_.hessian_structure(mode_, irow, jcol);
      return true;
    }
    ocp_.hessian(mode_, x, sigma, lambda, values);
    return true;
  }

 private:
  void shift_slacks(const std::vector<double>& src, std::vector<double>* dst) const {
    const int N = ocp_.horizon();
    for (int i = 1; i < N; ++i) (*dst)[ocp_.is(i)] = src[ocp_.is(i + 1)];
    (*dst)[ocp_.is(N)] = src[ocp_.is(N)];
  }

  Ocp ocp_;
  HessianMode mode_;
  bool rollout_;
};

// Single shooting (CondensedOcp): inputs and slacks only. The warm start shifts them (and their
// multipliers) one step; the states follow from the new measurement by simulation.
class CondensedTnlp final : public TnlpBase {
 public:
  CondensedTnlp(const model::Params& p, const SolverOptions& o) : ocp_(p, o.ocp), mode_(o.hessian) {
    size_points(ocp_.n(), ocp_.m());
  }

  Ocp& ocp() override { return ocp_.ms(); }

  void prepare_cold() override {
    ocp_.initial_guess(start_.x.data());
    have_multipliers_ = false;
  }
  void prepare_warm() override {
    const int N = ocp_.horizon();
    for (auto [src, dst] : {std::pair{&sol_.x, &start_.x}, std::pair{&sol_.zl, &start_.zl},
                            std::pair{&sol_.zu, &start_.zu}}) {
      shift(*src, dst);
    }
    ocp_.slacks_from_violation(start_.x.data());
    std::copy(sol_.lam.begin() + 2, sol_.lam.end(), start_.lam.begin());
    std::copy(sol_.lam.end() - 2, sol_.lam.end(), start_.lam.begin() + 2 * (N - 1));
    have_multipliers_ = true;
  }
  void fill(Plan* P) override {
    const int N = ocp_.horizon();
    const TightenedBounds& b = ocp_.ms().bounds();
    for (int i = 1; i <= N; ++i) {
      P->x[i] = ocp_.state(sol_.x.data(), i);
      // The pitch rows are nonlinear here, so Ipopt meets them to constr_viol_tol (plus its
      // bound relaxation), about 1e-8 rad, not exactly as the linear rows of multiple shooting:
      // the plan reports the slack its own pitch needs (at most ~2e-8 rad more than Ipopt's).
      const double a = P->x[i][model::kAlpha];
      P->slack[i - 1] = std::max({sol_.x[ocp_.is(i)], a - b.hi(i), b.lo(i) - a});
    }
    for (int i = 0; i < N; ++i) P->u[i] = ocp_.input(sol_.x.data(), i);
  }
  // The states are the simulation: the same shooting map gives them, so no defect.
  double max_defect() override { return 0.0; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = ocp_.n();
    m = ocp_.m();
    nnz_jac = ocp_.nnz_jacobian();
    nnz_h = ocp_.nnz_hessian(mode_);
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    ocp_.variable_bounds(xl, xu);
    ocp_.constraint_bounds(gl, gu);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start_.x.begin(), start_.x.end(), x);
    return start_multipliers(n, init_z, zl, zu, m, init_lambda, lambda);
  }
  bool eval_f(Index, const Number* x, bool new_x, Number& f) override {
    if (new_x) ocp_.invalidate();
    f = ocp_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* g) override {
    if (new_x) ocp_.invalidate();
    ocp_.objective_gradient(x, g);
    return std::all_of(g, g + n, [](double v) { return std::isfinite(v); });
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    if (new_x) ocp_.invalidate();
    ocp_.constraints(x, g);
    return std::all_of(g, g + m, [](double v) { return std::isfinite(v); });
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* irow, Index* jcol,
                  Number* values) override {
    if (values == nullptr) {
      ocp_.jacobian_structure(irow, jcol);
      return true;
    }
    if (new_x) ocp_.invalidate();
    ocp_.jacobian(x, values);
    return std::all_of(values, values + nele, [](double v) { return std::isfinite(v); });
  }
  bool eval_h(Index, const Number* x, bool new_x, Number sigma, Index, const Number* lambda, bool,
              Index, Index* irow, Index* jcol, Number* values) override {
    if (values == nullptr) {
      ocp_.hessian_structure(mode_, irow, jcol);
      return true;
    }
    if (new_x) ocp_.invalidate();
    ocp_.hessian(mode_, x, sigma, lambda, values);
    return true;
  }

 private:
  // Inputs and slacks one step ahead, the last repeated.
  void shift(const std::vector<double>& src, std::vector<double>* dst) const {
    const int N = ocp_.horizon();
    for (int i = 0; i < N - 1; ++i) (*dst)[ocp_.iu(i)] = src[ocp_.iu(i + 1)];
    (*dst)[ocp_.iu(N - 1)] = src[ocp_.iu(N - 1)];
    for (int i = 1; i < N; ++i) (*dst)[ocp_.is(i)] = src[ocp_.is(i + 1)];
    (*dst)[ocp_.is(N)] = src[ocp_.is(N)];
  }

  CondensedOcp ocp_;
  HessianMode mode_;
};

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

std::string hessian_options(HessianMode h, Formulation f) {
  switch (h) {
    case HessianMode::kExact:
      return "hessian_approximation exact\n";
    case HessianMode::kGaussNewton:
      // Multiple shooting: the cost Hessian does not depend on the iterate, Ipopt evaluates it
      // once per solve. Single shooting: S' Q S changes with the inputs.
      if (f == Formulation::kSingleShooting) return "hessian_approximation exact\n";
      return "hessian_approximation exact\nhessian_constant yes\n";
    case HessianMode::kQuasiNewton:
      return "hessian_approximation limited-memory\n";
  }
  return "";
}

// Sets "name value" lines with the type Ipopt registered for each name. Unlike
// OptionsList::ReadFromStream, which sets options so that they cannot be overwritten, this lets a
// later call change them (warm and cold starts switch options). Returns the first bad line.
std::string set_options(Ipopt::IpoptApplication* app, const std::string& text) {
  std::istringstream is(text);
  std::string name, value;
  Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
  while (is >> name >> value) {
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> r = app->RegOptions()->GetOption(name);
    bool ok = Ipopt::IsValid(r);
    if (ok) {
      switch (r->Type()) {
        case Ipopt::OT_Number:
          ok = o->SetNumericValue(name, std::stod(value));
          break;
        case Ipopt::OT_Integer:
          ok = o->SetIntegerValue(name, std::stoi(value));
          break;
        default:
          ok = o->SetStringValue(name, value);
      }
    }
    if (!ok) return name + " " + value;
  }
  return "";
}

}  // namespace

struct Solver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<TnlpBase> tnlp;
  bool warm_next = false;    // the next solve may warm-start
  int mode = -1;             // start mode whose options are set: 0 cold, 1 primal, 2 full
  int last_iterations = 0;   // of the previous solve
  bool solved_once = false;  // OptimizeTNLP has run (ReOptimizeTNLP needs it)
  std::string warm_text, primal_text, cold_text;  // options of the three start modes
  std::string extra_text;  // SolverOptions::ipopt_options, applied after either

  void set(const std::string& text) {
    std::string bad;
    try {
      bad = set_options(Ipopt::GetRawPtr(app), text);
    } catch (const std::exception&) {
      bad = text;
    }
    if (!bad.empty()) throw std::invalid_argument("nmpc: bad Ipopt option '" + bad + "'");
  }
};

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
  const bool single = o.ocp.formulation == Formulation::kSingleShooting;
  if (single) {
    s.tnlp = new CondensedTnlp(p, o);
  } else {
    s.tnlp = new NmpcTnlp(p, o);
  }
  s.app = IpoptApplicationFactory();
  // Never read ./ipopt.opt: every option is set here.
  s.app->Initialize("");
  std::ostringstream base;
  base << "sb yes\nprint_level 0\n" << hessian_options(o.hessian, o.ocp.formulation);
  base << "tol " << o.tolerance << "\n";
  if (o.tuned) {
    base << "max_iter " << o.max_iterations << "\n";
    // Multiple shooting: the pitch rows are linear. The variables are already scaled by W_x,
    // W_u (model.md), so Ipopt's gradient-based scaling only costs an evaluation.
    base << "jac_d_constant " << (single ? "no" : "yes") << "\n"
         << "nlp_scaling_method none\n"
         // The plan must satisfy the dynamics to 1e-8 (scaled) whenever it is used.
         << "constr_viol_tol 1e-8\n"
         << "acceptable_constr_viol_tol 1e-8\n"
         << "acceptable_tol 1e-4\n"
         << "acceptable_iter 5\n"
         // MUMPS reserves 1000 % extra workspace by default, allocated and freed every solve.
         << "mumps_mem_percent 10\n"
         // No MUMPS scaling (Ipopt's default 77, automatic): the NLP is scaled already; 0.31 ->
         // 0.28 ms per iteration, p99 4.0 -> 3.7 ms, same iterations (docs/nmpc.md).
         << "mumps_scaling 0\n"
         // No residual checks after MUMPS' backsolve (the KKT system is small and well scaled).
         << "fast_step_computation yes\n";
    s.warm_text =
        "warm_start_init_point yes\n"
        "mu_init 1e-4\n"
        "warm_start_bound_push 1e-6\n"
        "warm_start_slack_bound_push 1e-6\n"
        "warm_start_mult_bound_push 1e-6\n";
    // Primal-only warm start: the shifted point, Ipopt's own multiplier initialisation.
    // Its start is pushed only 1e-4 (Ipopt: 1e-2) into the interior: the bang-bang inputs of
    // the gust phase sit on their bounds (p99 13 -> 12 iterations, docs/nmpc.md).
    s.primal_text =
        "warm_start_init_point no\n"
        "mu_init 1e-4\n"
        "bound_push 1e-4\n"
        "bound_frac 1e-4\n";
    s.cold_text =
        "warm_start_init_point no\n"
        "mu_init 0.1\n"
        "bound_push 0.01\n"
        "bound_frac 0.01\n";
  } else {
    base << "max_iter 3000\n";
  }
  for (const std::string& opt : o.ipopt_options) s.extra_text += opt + "\n";
  s.set(base.str());
  // Both start modes are set once here, so that a bad option fails at construction.
  s.set(s.warm_text + s.primal_text + s.cold_text + s.extra_text);
  // The experiments' options go last in every mode.
  s.warm_text += s.extra_text;
  s.primal_text += s.extra_text;
  s.cold_text += s.extra_text;
  // Primal-only options (experiments): the other modes set them back to Ipopt's default.
  for (const std::string& opt : o.primal_options) {
    s.primal_text += opt + "\n";
    const std::string name = opt.substr(0, opt.find(' '));
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> r = s.app->RegOptions()->GetOption(name);
    if (!Ipopt::IsValid(r)) throw std::invalid_argument("nmpc: bad Ipopt option '" + opt + "'");
    std::ostringstream d;
    d.precision(17);
    d << name << " ";
    if (r->Type() == Ipopt::OT_Number) {
      d << r->DefaultNumber();
    } else if (r->Type() == Ipopt::OT_Integer) {
      d << r->DefaultInteger();
    } else {
      d << r->DefaultString();
    }
    s.warm_text += d.str() + "\n";
    s.cold_text += d.str() + "\n";
  }
  if (!o.primal_options.empty()) {
    s.set(s.primal_text);  // fails here on a bad value
    s.set(s.cold_text);    // the first solve is cold
  }
  s.mode = 0;
  plan_.horizon = s.tnlp->ocp().horizon();
  plan_.step_s = o.ocp.step_s;
}

Solver::~Solver() = default;

const Ocp& Solver::ocp() const { return impl_->tnlp->ocp(); }

void Solver::reset() { impl_->warm_next = false; }
bool Solver::next_is_warm() const { return impl_->warm_next; }

double Solver::last_defect() const { return impl_->tnlp->max_defect(); }

const Plan& Solver::solve(const model::State& x0, double wbar) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  TnlpBase& nlp = *s.tnlp;
  Ocp& ocp = nlp.ocp();
  Plan& P = plan_;
  P.wbar = wbar;
  P.iterations = 0;
  nlp.clear_result();
  Ipopt::ApplicationReturnStatus rs = Ipopt::Internal_Error;
  bool ran = false;
  if (ocp.set_problem(x0, wbar)) {
    const bool warm = options_.warm_start && s.warm_next;
    if (warm) {
      nlp.prepare_warm();
    } else {
      nlp.prepare_cold();
    }
    // Full warm start (multipliers too) while the previous solve was easy; primal only while
    // the active set is moving (docs/nmpc.md: the shifted multipliers then cost iterations).
    const int mode = !warm ? 0 : (s.last_iterations <= options_.full_warm_iterations ? 2 : 1);
    if (options_.tuned && mode != s.mode) {
      try {
        // Ipopt's option list copies the strings: a mode switch allocates, a solve in the same
        // mode does not.
        s.set(mode == 2 ? s.warm_text : mode == 1 ? s.primal_text : s.cold_text);
      } catch (const std::exception&) {
        // Checked at construction; cannot fail here.
      }
      s.mode = mode;
    }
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

namespace {

// Parses the derivative checker's lines ("... = v ~ approx [ rel ]") for the largest relative
// error, and its summary line for the error count.
void parse_check(const std::string& log, DerivativeCheck* r) {
  std::istringstream is(log);
  std::string line;
  r->max_rel_error = 0.0;
  r->max_rel_error_hessian = 0.0;
  while (std::getline(is, line)) {
    int count = 0;
    if (std::sscanf(line.c_str(), "Derivative checker detected %d error", &count) == 1) {
      r->errors = count;
      continue;
    }
    if (line.find('~') == std::string::npos) continue;
    const auto lb = line.rfind('['), rb = line.rfind(']');
    if (lb == std::string::npos || rb == std::string::npos || rb < lb) continue;
    double rel = 0.0;
    if (std::sscanf(line.c_str() + lb + 1, "%lf", &rel) == 1) {
      r->max_rel_error = std::max(r->max_rel_error, rel);
      if (line.find("hess") != std::string::npos) {
        r->max_rel_error_hessian = std::max(r->max_rel_error_hessian, rel);
      }
      ++r->entries;
    }
  }
  if (r->errors < 0 && log.find("No errors detected by derivative checker") != std::string::npos) {
    r->errors = 0;
  }
}

}  // namespace

DerivativeCheck Solver::check_derivatives(const model::State& x0, double wbar, bool second_order,
                                          double tolerance) {
  DerivativeCheck r;
  TnlpBase& nlp = *impl_->tnlp;
  if (!nlp.ocp().set_problem(x0, wbar)) return r;
  nlp.prepare_cold();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Initialize("");
  std::ostringstream out;
  Ipopt::SmartPtr<Ipopt::StreamJournal> j = new Ipopt::StreamJournal("check", Ipopt::J_WARNING);
  j->SetOutputStream(&out);
  app->Jnlst()->AddJournal(Ipopt::GetRawPtr(j));
  std::ostringstream opts;
  opts << "sb yes\nprint_level 0\n"
       << hessian_options(options_.hessian, options_.ocp.formulation) << "derivative_test "
       << (second_order && options_.hessian != HessianMode::kQuasiNewton ? "second-order"
                                                                         : "first-order")
       << "\nderivative_test_print_all yes\npoint_perturbation_radius 0\n"
       << "derivative_test_tol " << tolerance << "\nmax_iter 0\nnlp_scaling_method none\n";
  bool ok = true;
  nlp.ocp().set_fixed_initial_state(false);
  try {
    ok = set_options(Ipopt::GetRawPtr(app), opts.str()).empty();
    if (ok) app->OptimizeTNLP(impl_->tnlp);
  } catch (...) {
    ok = false;
  }
  nlp.ocp().set_fixed_initial_state(true);
  if (!ok) return r;
  r.ran = true;
  r.log = out.str();
  parse_check(r.log, &r);
  impl_->warm_next = false;  // the checker overwrote the stored solution
  return r;
}

}  // namespace gustguard::nmpc
