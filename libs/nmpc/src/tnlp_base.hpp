#pragma once
// What the solver needs of either formulation's TNLP adapter (nlp_adapter.hpp): the starting
// point (cold guess or shifted previous solution), the result, the solve budget, and the plan
// filled from the solution. Internal to libs/nmpc.
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <vector>

#include "gustguard/nmpc/ocp.hpp"
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::nmpc::detail {

// A primal-dual point: the variables, their bound multipliers, the constraint multipliers.
struct PrimalDual {
  std::vector<double> x, zl, zu, lam;
  void resize(int n, int m) {
    x.assign(n, 0.0);
    zl.assign(n, 0.0);
    zu.assign(n, 0.0);
    lam.assign(m, 0.0);
  }
};

class TnlpBase : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  // The multiple-shooting Ocp, which holds the model, the bounds and the measured state.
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

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start_.x.begin(), start_.x.end(), x);
    // Ipopt makes its own multipliers when there are none to warm-start from.
    if ((init_z || init_lambda) && !have_multipliers_) return false;
    if (init_z) {
      std::copy(start_.zl.begin(), start_.zl.begin() + n, zl);
      std::copy(start_.zu.begin(), start_.zu.begin() + n, zu);
    }
    if (init_lambda) std::copy(start_.lam.begin(), start_.lam.begin() + m, lambda);
    return true;
  }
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
  void size_points(int n, int m) {
    start_.resize(n, m);
    sol_.resize(n, m);
  }

  PrimalDual start_;  // starting point of the next solve
  PrimalDual sol_;    // last solution
  bool have_multipliers_ = false;

 private:
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  int iterations_ = 0;
  double objective_ = 0.0;
  bool finalized_ = false;
  bool timed_out_ = false, deadline_on_ = false;
  std::chrono::steady_clock::time_point deadline_{};
};

}  // namespace gustguard::nmpc::detail
