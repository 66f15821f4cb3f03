// Solver::check_derivatives: Ipopt's derivative checker on the solver's NLP, and the parser of
// its output.
#include <IpIpoptApplication.hpp>
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "ipopt_options.hpp"
#include "solver_impl.hpp"

namespace gustguard::nmpc {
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
                                          double tolerance, const DisturbanceInput& d) {
  DerivativeCheck r;
  detail::TnlpBase& nlp = *impl_->tnlp;
  if (!nlp.ocp().set_problem(x0, wbar, d)) return r;
  nlp.prepare_cold();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Initialize("");
  std::ostringstream out;
  Ipopt::SmartPtr<Ipopt::StreamJournal> j = new Ipopt::StreamJournal("check", Ipopt::J_WARNING);
  j->SetOutputStream(&out);
  app->Jnlst()->AddJournal(Ipopt::GetRawPtr(j));
  std::ostringstream opts;
  opts << "sb yes\nprint_level 0\n"
       << detail::hessian_options(options_.hessian, options_.ocp.formulation) << "derivative_test "
       << (second_order && options_.hessian != HessianMode::kQuasiNewton ? "second-order"
                                                                         : "first-order")
       << "\nderivative_test_print_all yes\npoint_perturbation_radius 0\n"
       << "derivative_test_tol " << tolerance << "\nmax_iter 0\nnlp_scaling_method none\n";
  bool ok = true;
  nlp.ocp().set_fixed_initial_state(false);
  try {
    ok = detail::set_options(Ipopt::GetRawPtr(app), opts.str()).empty();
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
