#include "gustguard/study/prescient.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"

namespace gustguard::study {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using model::InputJacobian;
using model::State;
using model::StateJacobian;

constexpr double kDt = 1e-3;  // plant step [s]

// Epigraph form: minimise z subject to +-x[s](t_c) - z <= 0 at every constraint time t_c, with
// the flap commands u_0..u_{M-1} as variables (single shooting: M is small, the model cheap, and
// the forward sensitivities give an exact Jacobian). Quasi-Newton Hessian.
class PrescientNlp final : public Ipopt::TNLP {
 public:
  PrescientNlp(const model::Params& p, const model::Gust& g, const State& x0,
               const PrescientOptions& o, std::vector<double> start)
      : m_(p), gust_(g), x0_(x0), o_(o), start_(std::move(start)) {
    horizon_ = g.end_s() + o.tail_s;
    steps_ = static_cast<int>(std::lround(horizon_ / kDt));
    per_control_ = static_cast<int>(std::lround(o.control_step_s / kDt));
    M_ = (steps_ + per_control_ - 1) / per_control_;
    per_constraint_ = std::max(1, static_cast<int>(std::lround(o.constraint_step_s / kDt)));
    for (int k = per_constraint_; k <= steps_; k += per_constraint_) con_steps_.push_back(k);
    beta_max_ = p.beta_max;
    value_.assign(con_steps_.size(), 0.0);
    sens_.assign(con_steps_.size(), std::vector<double>(M_, 0.0));
    start_.resize(M_, 0.0);
  }

  std::vector<double> best;
  double best_z = 0.0;
  bool ok = false;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = M_ + 1;
    m = 2 * static_cast<Index>(con_steps_.size());
    nnz_jac = 0;
    for (int k : con_steps_) nnz_jac += 2 * (active_controls(k) + 1);
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < M_; ++i) {
      xl[i] = -beta_max_;
      xu[i] = beta_max_;
    }
    xl[n - 1] = 0.0;
    xu[n - 1] = 1e19;
    for (Index j = 0; j < m; ++j) {
      gl[j] = -1e19;
      gu[j] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < M_; ++i) x[i] = std::clamp(start_[i], -beta_max_, beta_max_);
    simulate(x, false);
    double z = 0.0;
    for (double v : value_) z = std::max(z, std::fabs(v));
    x[n - 1] = z;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = x[n - 1];
    return true;
  }
  bool eval_grad_f(Index n, const Number*, bool, Number* g) override {
    std::fill(g, g + n, 0.0);
    g[n - 1] = 1.0;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool new_x, Index, Number* g) override {
    if (new_x || !have_values_) simulate(x, true);
    for (size_t c = 0; c < con_steps_.size(); ++c) {
      g[2 * c] = value_[c] - x[n - 1];
      g[2 * c + 1] = -value_[c] - x[n - 1];
    }
    return true;
  }
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (size_t c = 0; c < con_steps_.size(); ++c) {
        const int na = active_controls(con_steps_[c]);
        for (int side = 0; side < 2; ++side) {
          for (int j = 0; j < na; ++j) {
            iRow[k] = static_cast<Index>(2 * c + side);
            jCol[k++] = j;
          }
          iRow[k] = static_cast<Index>(2 * c + side);
          jCol[k++] = n - 1;
        }
      }
      return true;
    }
    if (new_x || !have_values_) simulate(x, true);
    Index k = 0;
    for (size_t c = 0; c < con_steps_.size(); ++c) {
      const int na = active_controls(con_steps_[c]);
      for (int side = 0; side < 2; ++side) {
        const double sgn = side == 0 ? 1.0 : -1.0;
        for (int j = 0; j < na; ++j) values[k++] = sgn * sens_[c][j];
        values[k++] = -1.0;
      }
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number, Index, const Number*, bool, Index, Index*, Index*,
              Number*) override {
    return false;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    ok = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    best.assign(x, x + n - 1);
    best_z = obj;
  }

 private:
  // Controls that influence the state at step k (command j acts over steps j*pc .. j*pc+pc-1).
  int active_controls(int k) const { return std::min(M_, (k + per_control_ - 1) / per_control_); }

  // 1 ms RK4 from x0 with the gust; records x[s] at the constraint steps and, when asked, its
  // sensitivities to every command by forward propagation of the step's Jacobians.
  void simulate(const Number* u, bool with_sens) {
    State x = x0_;
    S_.setZero(5, M_);
    S_next_.setZero(5, M_);
    size_t c = 0;
    const int s = o_.state_index;
    for (int k = 0; k < steps_; ++k) {
      const int j = std::min(M_ - 1, k / per_control_);
      const double uj = u[j];
      const double t = k * kDt;
      if (with_sens) {
        StateJacobian Phi;
        InputJacobian Gam;
        x = model::rk4_step(m_, x, uj, kDt, model::StepForcing::of(gust_, t, kDt), &Phi, &Gam);
        const int na = j + 1;
        S_next_.leftCols(na).noalias() = Phi * S_.leftCols(na);
        S_next_.col(j) += Gam;
        S_.swap(S_next_);
      } else {
        x = model::rk4_step(m_, x, uj, t, kDt, gust_);
      }
      if (c < con_steps_.size() && k + 1 == con_steps_[c]) {
        value_[c] = x[s];
        if (with_sens) {
          for (int i = 0; i < M_; ++i) sens_[c][i] = S_(s, i);
        }
        ++c;
      }
    }
    have_values_ = with_sens;
  }

  model::WingModel m_;
  model::Gust gust_;
  State x0_;
  PrescientOptions o_;
  std::vector<double> start_;
  double horizon_ = 0.0, beta_max_ = 0.0;
  int steps_ = 0, per_control_ = 10, per_constraint_ = 5, M_ = 0;
  std::vector<int> con_steps_;
  std::vector<double> value_;
  std::vector<std::vector<double>> sens_;
  Eigen::Matrix<double, 5, Eigen::Dynamic> S_, S_next_;  // dx/du, preallocated
  bool have_values_ = false;
};

}  // namespace

double simulate_peak(const model::Params& p, const model::Gust& g, const model::State& x0,
                     const std::vector<double>& beta_c, double control_step_s, double horizon_s,
                     int state_index) {
  const model::WingModel m(p);
  const int steps = static_cast<int>(std::lround(horizon_s / kDt));
  const int per = static_cast<int>(std::lround(control_step_s / kDt));
  State x = x0;
  double peak = std::fabs(x[state_index]);
  for (int k = 0; k < steps; ++k) {
    const size_t j = static_cast<size_t>(k / per);
    const double u = j < beta_c.size() ? std::clamp(beta_c[j], -p.beta_max, p.beta_max) : 0.0;
    x = model::rk4_step(m, x, u, k * kDt, kDt, g);
    peak = std::max(peak, std::fabs(x[state_index]));
  }
  return peak;
}

PrescientResult prescient_bound(const model::Params& p, const model::Gust& g,
                                const model::State& x0, const PrescientOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  PrescientResult r;
  r.control_step_s = o.control_step_s;
  const double horizon = g.end_s() + o.tail_s;
  const int M = static_cast<int>(std::ceil(horizon / o.control_step_s - 1e-9));
  const double bm = p.beta_max;

  // Starts: no flap; full flap one way, then the other, switching at several times (the optimum
  // of a min-max with a bounded input tends to be bang-bang); a smooth anti-gust shape.
  std::vector<std::pair<std::string, std::vector<double>>> starts;
  starts.push_back({"zero", std::vector<double>(M, 0.0)});
  for (double sw : {0.1, 0.2, 0.3}) {
    for (double sign : {1.0, -1.0}) {
      std::vector<double> u(M);
      for (int j = 0; j < M; ++j)
        u[j] = (j * o.control_step_s < g.start_s + sw ? sign : -sign) * bm;
      starts.push_back({"bang_" + std::string(sign > 0 ? "pos" : "neg") + "_switch_" +
                            std::to_string(static_cast<int>(sw * 1000)) + "ms",
                        u});
    }
  }
  {
    std::vector<double> u(M);
    for (int j = 0; j < M; ++j)
      u[j] = 0.5 * bm * std::sin(2.0 * model::kPi * g.frequency_hz * j * o.control_step_s);
    starts.push_back({"sine", u});
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("option_file_name", "");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetNumericValue("acceptable_tol", 1e-4);
  if (app->Initialize() != Ipopt::Solve_Succeeded) return r;

  double best = 1e300;
  for (const auto& [name, u0] : starts) {
    if (!o.starts.empty() && std::find(o.starts.begin(), o.starts.end(), name) == o.starts.end()) {
      continue;
    }
    Ipopt::SmartPtr<PrescientNlp> nlp = new PrescientNlp(p, g, x0, o, u0);
    const auto ts = std::chrono::steady_clock::now();
    app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    if (std::getenv("GG_PRESCIENT_DEBUG")) {
      std::fprintf(stderr, "prescient start %s: %d iterations, %.2f s\n", name.c_str(),
                   IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : -1,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
    }
    ++r.starts;
    if (nlp->ok) ++r.converged_starts;
    // Whatever Ipopt returned, the figure is the plant's own 1 ms simulation of the history.
    const std::vector<double> hist = nlp->best.empty() ? u0 : nlp->best;
    const double peak = simulate_peak(p, g, x0, hist, o.control_step_s, horizon, o.state_index);
    r.start_peaks.push_back(peak);
    if (peak < best) {
      best = peak;
      r.beta_c = hist;
      r.best_start = name;
    }
  }
  r.peak = best;
  r.peak_deg_or_mm = o.state_index == model::kAlpha ? model::rad2deg(best) : 1e3 * best;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace gustguard::study
