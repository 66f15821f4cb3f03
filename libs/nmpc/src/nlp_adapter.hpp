#pragma once
// One Ipopt TNLP for either formulation: forwards Ipopt's calls to the problem (Ocp, multiple
// shooting, or CondensedOcp, single shooting) and keeps the solution and its multipliers for the
// next warm start (warm_start.hpp). Internal to libs/nmpc.
#include <algorithm>
#include <cmath>
#include <vector>

#include "gustguard/nmpc/condensed_ocp.hpp"
#include "gustguard/nmpc/ocp.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "tnlp_base.hpp"
#include "warm_start.hpp"

namespace gustguard::nmpc::detail {

// The plan from a solution x of each formulation (solution.cpp).
void fill_plan(const Ocp& ocp, const std::vector<double>& x, Plan* P);
void fill_plan(CondensedOcp& ocp, const std::vector<double>& x, Plan* P);
// Largest |shooting defect| of x in scaled units; single shooting has none by construction (the
// states are the simulation).
inline double max_defect(const Ocp& ocp, const std::vector<double>& x) {
  return ocp.max_defect(x.data());
}
inline double max_defect(const CondensedOcp&, const std::vector<double>&) { return 0.0; }

inline Ocp& shooting_ocp(Ocp& o) { return o; }
inline Ocp& shooting_ocp(CondensedOcp& o) { return o.ms(); }
inline void shift(Ocp& o, const PrimalDual& sol, PrimalDual* start, bool rollout) {
  shift_solution(o, sol, start, rollout);
}
// Single shooting always re-simulates: its states are not variables.
inline void shift(CondensedOcp& o, const PrimalDual& sol, PrimalDual* start, bool) {
  shift_solution(o, sol, start);
}

template <class Problem>
class NlpAdapter final : public TnlpBase {
 public:
  NlpAdapter(const model::Params& p, const SolverOptions& o)
      : problem_(p, o.ocp), mode_(o.hessian), rollout_(o.warm_rollout) {
    size_points(problem_.n(), problem_.m());
  }

  Ocp& ocp() override { return shooting_ocp(problem_); }
  void prepare_cold() override {
    problem_.initial_guess(start_.x.data());
    have_multipliers_ = false;
  }
  void prepare_warm() override {
    shift(problem_, sol_, &start_, rollout_);
    have_multipliers_ = true;
  }
  void fill(Plan* P) override { fill_plan(problem_, sol_.x, P); }
  double max_defect() override { return detail::max_defect(problem_, sol_.x); }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = problem_.n();
    m = problem_.m();
    nnz_jac = problem_.nnz_jacobian();
    nnz_h = problem_.nnz_hessian(mode_);
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    problem_.variable_bounds(xl, xu);
    problem_.constraint_bounds(gl, gu);
    return true;
  }
  // Every evaluation drops the cache at a new point (the problems also compare the point: Ipopt's
  // derivative checker evaluates perturbed points without new_x) and refuses a non-finite value.
  bool eval_f(Index, const Number* x, bool new_x, Number& f) override {
    if (new_x) problem_.invalidate();
    f = problem_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* g) override {
    if (new_x) problem_.invalidate();
    problem_.objective_gradient(x, g);
    return finite(g, n);
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    if (new_x) problem_.invalidate();
    problem_.constraints(x, g);
    return finite(g, m);
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* irow, Index* jcol,
                  Number* values) override {
    if (values == nullptr) {
      problem_.jacobian_structure(irow, jcol);
      return true;
    }
    if (new_x) problem_.invalidate();
    problem_.jacobian(x, values);
    return finite(values, nele);
  }
  bool eval_h(Index, const Number* x, bool new_x, Number sigma, Index, const Number* lambda, bool,
              Index, Index* irow, Index* jcol, Number* values) override {
    if (values == nullptr) {
      problem_.hessian_structure(mode_, irow, jcol);
      return true;
    }
    if (new_x) problem_.invalidate();
    problem_.hessian(mode_, x, sigma, lambda, values);
    return true;
  }

 private:
  static bool finite(const Number* v, Index n) {
    return std::all_of(v, v + n, [](double d) { return std::isfinite(d); });
  }

  Problem problem_;
  HessianMode mode_;
  bool rollout_;
};

}  // namespace gustguard::nmpc::detail
