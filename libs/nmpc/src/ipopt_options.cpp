#include "ipopt_options.hpp"

#include <sstream>
#include <stdexcept>

namespace gustguard::nmpc::detail {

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

namespace {

// "name default" for a registered option, to undo a mode's own setting in the other modes.
std::string default_of(Ipopt::IpoptApplication* app, const std::string& opt) {
  const std::string name = opt.substr(0, opt.find(' '));
  Ipopt::SmartPtr<const Ipopt::RegisteredOption> r = app->RegOptions()->GetOption(name);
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
  return d.str();
}

}  // namespace

void IpoptSettings::set(const std::string& text) {
  std::string bad;
  try {
    bad = set_options(app_, text);
  } catch (const std::exception&) {
    bad = text;
  }
  if (!bad.empty()) throw std::invalid_argument("nmpc: bad Ipopt option '" + bad + "'");
}

IpoptSettings::IpoptSettings(Ipopt::IpoptApplication* app, const SolverOptions& o)
    : app_(app), tuned_(o.tuned) {
  const bool single = o.ocp.formulation == Formulation::kSingleShooting;
  std::ostringstream base;
  base << "sb yes\nprint_level 0\n" << hessian_options(o.hessian, o.ocp.formulation);
  base << "tol " << o.tolerance << "\n";
  if (o.tuned) {
    base << "max_iter " << o.max_iterations << "\n";
    // Multiple shooting: the pitch rows are linear. The variables are already scaled by W_x,
    // W_u (docs/nmpc.md, "Formulations"), so Ipopt's gradient-based scaling only costs an
    // evaluation.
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
         // 0.28 ms per iteration, p99 4.0 -> 3.7 ms, same iterations (decision 0017).
         << "mumps_scaling 0\n"
         // No residual checks after MUMPS' backsolve (the KKT system is small and well scaled).
         << "fast_step_computation yes\n";
    full_text_ =
        "warm_start_init_point yes\n"
        "mu_init 1e-4\n"
        "warm_start_bound_push 1e-6\n"
        "warm_start_slack_bound_push 1e-6\n"
        "warm_start_mult_bound_push 1e-6\n";
    // Primal-only warm start: the shifted point, Ipopt's own multiplier initialisation.
    // Its start is pushed only 1e-4 (Ipopt: 1e-2) into the interior: the bang-bang inputs of
    // the gust phase sit on their bounds (p99 13 -> 12 iterations, decision 0016).
    primal_text_ =
        "warm_start_init_point no\n"
        "mu_init 1e-4\n"
        "bound_push 1e-4\n"
        "bound_frac 1e-4\n";
    cold_text_ =
        "warm_start_init_point no\n"
        "mu_init 0.1\n"
        "bound_push 0.01\n"
        "bound_frac 0.01\n";
  } else {
    base << "max_iter 3000\n";
  }
  std::string extra;  // SolverOptions::ipopt_options, applied last in every mode
  for (const std::string& opt : o.ipopt_options) extra += opt + "\n";
  set(base.str());
  // Every start mode is set once here, so that a bad option fails at construction.
  set(full_text_ + primal_text_ + cold_text_ + extra);
  full_text_ += extra;
  primal_text_ += extra;
  cold_text_ += extra;
  // Primal-only options (experiments): the other modes set them back to Ipopt's default.
  for (const std::string& opt : o.primal_options) {
    primal_text_ += opt + "\n";
    const std::string d = default_of(app_, opt);
    full_text_ += d + "\n";
    cold_text_ += d + "\n";
  }
  if (!o.primal_options.empty()) {
    set(primal_text_);  // fails here on a bad value
    set(cold_text_);    // the first solve is cold
  }
  mode_ = StartMode::kCold;
}

void IpoptSettings::use(StartMode m) {
  if (!tuned_ || m == mode_) return;
  try {
    set(m == StartMode::kFull ? full_text_ : m == StartMode::kPrimal ? primal_text_ : cold_text_);
  } catch (const std::exception&) {
    // Checked at construction; cannot fail here.
  }
  mode_ = m;
}

}  // namespace gustguard::nmpc::detail
