// gustguard-bench-nmpc: NMPC solve times along a closed-loop G = 4 m/s run.
//
// 1. Closed loop: the plant (RK4, 1 ms, with the gust) under nominal NMPC at 100 Hz, u0*
//    applied over each 10 ms tick; records the state at every tick.
// 2. The tuned solver re-solves those states in sequence, warm-started as in the loop (timed).
// 3. The baseline (cold start, quasi-Newton Hessian, Ipopt's default options) solves the same
//    states, in the same process.
// Prints one JSON line on stdout; diagnostics go to stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "disturbance_laws.hpp"
#include "gustguard/indi/disturbance_estimator.hpp"
#include "gustguard/indi/sensor_filter.hpp"
#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/from_scenario.hpp"
#include "gustguard/nmpc/solver.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace {

using gustguard::model::State;
namespace nmpc = gustguard::nmpc;
namespace model = gustguard::model;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

struct Stats {
  std::vector<double> ms;
  std::vector<double> cpu;  // [ms] thread CPU time per solve (the machine is shared)
  std::vector<int> iters;
  std::map<std::string, int> statuses;
  int failures = 0;
  void add(const nmpc::Plan& p, double cpu_ms = 0.0) {
    ms.push_back(p.solve_ms);
    cpu.push_back(cpu_ms);
    iters.push_back(p.iterations);
    ++statuses[nmpc::to_string(p.status)];
    if (!p.usable()) ++failures;
  }
  double pct(double q, bool use_cpu = false) const {
    std::vector<double> v = use_cpu ? cpu : ms;
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0.0;
    // Nearest-rank percentile.
    const size_t k = static_cast<size_t>(std::ceil(q * v.size()));
    return v[std::clamp<size_t>(k, 1, v.size()) - 1];
  }
  // Nearest-rank percentile of the iteration counts.
  int iter_pct(double q) const {
    std::vector<int> v = iters;
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0;
    const size_t k = static_cast<size_t>(std::ceil(q * v.size()));
    return v[std::clamp<size_t>(k, 1, v.size()) - 1];
  }
  double mean_iters() const {
    double s = 0.0;
    for (int i : iters) s += i;
    return iters.empty() ? 0.0 : s / iters.size();
  }
};

nmpc::HessianMode parse_hessian(const std::string& s) {
  if (s == "exact") return nmpc::HessianMode::kExact;
  if (s == "quasi_newton") return nmpc::HessianMode::kQuasiNewton;
  return nmpc::HessianMode::kGaussNewton;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"NMPC solve-time benchmark along a closed-loop G = 4 m/s run"};
  double duration = 5.0, gust = 4.0, q_u = -1.0, wbar = 0.0, l1 = -1.0, l2 = -1.0;
  int substeps = 0, full_warm = -100, hess_sub = 0, horizon = 0;
  std::string hessian = "default", trace, formulation = "default", law = "none";
  double decay_s = 0.05;
  std::string against;  // a second law solved beside the first, tick by tick
  // --disturbance preview: the gust sensor of deploy/scenarios/preview_nmpc_g4.yaml.
  double lead_ms = 100.0, noise = 0.05, bandwidth_hz = 50.0, smooth_ms = 20.0, deadband = 0.15;
  std::vector<std::string> opts;
  bool no_baseline = false, rollout = false, cold = false, malloc_tuning = false;
  bool kernel_clock = false, no_clock_pass = false;
  double time_limit_ms = 0.0;
  cli.add_option("--time-limit-ms", time_limit_ms, "solve budget of the tuned solver (0: none)");
  cli.add_option("--duration", duration, "simulated time [s]");
  cli.add_option("--gust", gust, "gust amplitude G [m/s]");
  cli.add_option("--q-u", q_u, "input weight Q_u (default: the configuration's)");
  cli.add_option("--slack-l1", l1, "linear slack penalty [1/rad] (default: configuration)");
  cli.add_option("--slack-l2", l2, "quadratic slack penalty [1/rad^2] (default: configuration)");
  cli.add_option("--wbar", wbar, "residue bound for the tightening [rad/s^2]");
  cli.add_option("--substeps", substeps, "RK4 substeps per interval (default: configuration)");
  cli.add_option("--horizon", horizon, "horizon N in 10 ms steps (default: configuration)")
      ->check(CLI::Range(1, nmpc::kMaxHorizon));
  cli.add_option("--hessian", hessian, "exact | gauss_newton | quasi_newton");
  cli.add_option("--hessian-substeps", hess_sub, "RK4 substeps of the exact Hessian's curvature");
  cli.add_option("--formulation", formulation, "multiple_shooting | single_shooting");
  cli.add_option("--disturbance", law,
                 "what the prediction carries: none | hold | decay (INDI's estimate from the "
                 "loop's states) | gust_preview (the true gust over the horizon) | preview (a gust "
                 "sensor's reports, the decay law beyond them)")
      ->check(CLI::IsMember({"none", "hold", "decay", "gust_preview", "preview"}));
  cli.add_option("--lead-ms", lead_ms, "--disturbance preview: the sensor's lead [ms]");
  cli.add_option("--noise", noise, "--disturbance preview: noise std / gust amplitude");
  cli.add_option("--bandwidth-hz", bandwidth_hz, "--disturbance preview: sensor lag [Hz]");
  cli.add_option("--smooth-ms", smooth_ms, "--disturbance preview: averaging window [ms]");
  cli.add_option("--deadband-mps", deadband, "--disturbance preview: still-air band [m/s]");
  cli.add_option("--decay-s", decay_s, "time constant of --disturbance decay [s]");
  cli.add_option("--against", against,
                 "a second law (none | hold | decay) solved over the same states, alternating "
                 "solve by solve with the first on a solver of its own, so that both see the same "
                 "load: its medians, p99s and the ratios (--disturbance preview against decay: "
                 "the solve with the preview against without)")
      ->check(CLI::IsMember({"none", "hold", "decay"}));
  cli.add_flag("--malloc-tuning", malloc_tuning, "mallopt trim/mmap thresholds at construction");
  cli.add_option("--opt", opts, "extra Ipopt option 'name value' for the tuned solver");
  std::vector<std::string> primal_opts;
  cli.add_option("--primal-opt", primal_opts, "extra Ipopt option for primal warm starts only");
  cli.add_option("--trace", trace, "write the closed loop's t, alpha, beta_c, solve_ms as CSV");
  cli.add_flag("--no-rollout", rollout, "warm start keeps the shifted states as they are");
  cli.add_option("--full-warm-iterations", full_warm,
                 "full warm start only after a solve of at most this many iterations");
  cli.add_flag("--cold", cold, "the tuned solver starts every solve cold");
  cli.add_flag("--no-baseline", no_baseline, "skip the baseline");
  cli.add_flag("--kernel-clock", kernel_clock,
               "the tuned solver lets Ipopt's getrusage calls reach the kernel");
  cli.add_flag("--no-clock-pass", no_clock_pass,
               "skip the second tuned pass with the other getrusage setting");
  CLI11_PARSE(cli, argc, argv);

  gustguard::scenario::ControllerConfig cc;  // the configuration's defaults
  nmpc::SolverOptions tuned = nmpc::solver_options(cc);
  if (q_u >= 0.0) tuned.ocp.Q_u = q_u;
  if (l1 >= 0.0) tuned.ocp.slack_l1 = l1;
  if (l2 >= 0.0) tuned.ocp.slack_l2 = l2;
  if (substeps > 0) tuned.ocp.rk4_substeps = substeps;
  if (horizon > 0) tuned.ocp.horizon = horizon;
  const model::Gust g{gust, 2.0, 0.0};
  tuned.ocp.disturbance.law = law == "hold"           ? nmpc::DisturbanceLaw::kHold
                              : law == "decay"        ? nmpc::DisturbanceLaw::kDecay
                              : law == "gust_preview" ? nmpc::DisturbanceLaw::kGustPreview
                              : law == "preview"      ? nmpc::DisturbanceLaw::kPreview
                                                      : nmpc::DisturbanceLaw::kNone;
  tuned.ocp.disturbance.decay_s = decay_s;
  tuned.ocp.disturbance.gust = g;
  if (hessian != "default") tuned.hessian = parse_hessian(hessian);
  if (formulation != "default") {
    tuned.ocp.formulation = formulation == "single_shooting" ? nmpc::Formulation::kSingleShooting
                                                             : nmpc::Formulation::kMultipleShooting;
  }
  if (malloc_tuning) tuned.malloc_tuning = true;
  if (kernel_clock) tuned.quiet_ipopt_clock = false;
  tuned.time_limit_ms = time_limit_ms;
  if (hess_sub > 0) tuned.ocp.hessian_substeps = hess_sub;
  tuned.ipopt_options = opts;
  tuned.primal_options = primal_opts;
  if (rollout) tuned.warm_rollout = false;
  if (cold) tuned.warm_start = false;
  if (full_warm != -100) tuned.full_warm_iterations = full_warm;
  nmpc::SolverOptions base = tuned;
  base.time_limit_ms = 0.0;
  base.hessian = nmpc::HessianMode::kQuasiNewton;
  base.warm_start = false;
  base.tuned = false;
  base.ocp.formulation = nmpc::Formulation::kMultipleShooting;  // a first implementation's NLP
  base.malloc_tuning = false;
  base.ipopt_options.clear();
  base.primal_options.clear();
  base.ocp.disturbance = {};  // the baseline predicts with the nominal model
  // and at the configuration's horizon, so that every --horizon run has the same reference.
  base.ocp.horizon = nmpc::solver_options(cc).ocp.horizon;

  const model::Params params = model::load_params("paper");
  const model::WingModel plant(params);
  const double dt = 0.001;
  const int per_tick = 10;
  const int ticks = static_cast<int>(std::lround(duration / (per_tick * dt)));

  // 1. Closed loop. INDI's filter and estimator run on every 1 ms state, as the indi stage
  //    runs them, and the solve is given their estimate (used under a disturbance law).
  std::vector<State> states;
  std::vector<nmpc::DisturbanceInput> inputs;
  // The preview each solve had (--disturbance preview), kept so that the replays below see it.
  std::vector<std::unique_ptr<nmpc::GustPreview>> previews;
  model::GustSensorConfig sc;
  sc.lead_s = 1e-3 * lead_ms;
  sc.noise_std_mps = noise * gust;
  sc.bandwidth_hz = bandwidth_hz;
  model::GustSensor sensor(sc, g, dt);
  nmpc::GustPreview preview;
  preview.set_smoothing(1e-3 * smooth_ms);
  preview.set_deadband(deadband);
  std::vector<double> alpha_trace;
  bench::LawRecord laws;  // the estimate per tick and the true disturbance per sample
  Stats loop;
  {
    nmpc::Solver solver(params, tuned);
    const gustguard::scenario::IndiConfig ic;
    gustguard::indi::SensorFilter filter(
        {ic.filter_order, ic.filter_cutoff_hz, ic.filter_damping, dt});
    const gustguard::indi::DisturbanceEstimator estimator(params);
    State x = State::Zero();
    filter.update(x);
    laws.add_sample(plant, x, g.velocity(0.0));
    FILE* tf = trace.empty() ? nullptr : std::fopen(trace.c_str(), "w");
    if (tf)
      std::fprintf(tf, "t,alpha_deg,h_mm,beta_c_deg,status,iterations,solve_ms,mismatch,w_alpha\n");
    State predicted = State::Zero();  // the previous plan's x*_1
    for (int k = 0; k < ticks; ++k) {
      states.push_back(x);
      nmpc::DisturbanceInput d;
      d.w = estimator.estimate(filter.x(), filter.xdot());
      d.t_s = k * per_tick * dt;
      if (law == "preview") {
        sensor.step(static_cast<long>(k) * per_tick,
                    [&](const model::GustMeasurement& m) { preview.add(m); });
        previews.push_back(std::make_unique<nmpc::GustPreview>(preview));
        d.preview = previews.back().get();
      }
      inputs.push_back(d);
      laws.add_estimate(d.w);
      double mismatch = 0.0;  // [scaled] how far the plant went from the last prediction
      for (int j = 0; j < model::kNx; ++j) {
        mismatch = std::max(mismatch, std::fabs(x[j] - predicted[j]) / nmpc::Ocp::kWx[j]);
      }
      const nmpc::Plan& p = solver.solve(x, wbar, d);
      predicted = p.x[1];
      loop.add(p);
      const double u = p.usable() ? p.u[0] : 0.0;
      if (tf) {
        std::fprintf(tf, "%.3f,%.6f,%.6f,%.6f,%s,%d,%.4f,%.3g,%.6g\n", k * per_tick * dt,
                     model::rad2deg(x[model::kAlpha]), 1e3 * x[model::kH], model::rad2deg(u),
                     nmpc::to_string(p.status), p.iterations, p.solve_ms, mismatch, d.w[1]);
      }
      for (int j = 0; j < per_tick; ++j) {
        const double t = (k * per_tick + j) * dt;
        x = model::rk4_step(plant, x, u, t, dt, g);
        filter.update(x);
        laws.add_sample(plant, x, g.velocity(t + dt));
        alpha_trace.push_back(x[model::kAlpha]);
      }
    }
    if (tf) std::fclose(tf);
  }
  double peak = 0.0, lo = 1e9, hi = -1e9, last_above = 0.0;
  const size_t last_s = std::min<size_t>(alpha_trace.size(), 1000);
  for (size_t i = 0; i < alpha_trace.size(); ++i) {
    peak = std::max(peak, std::fabs(alpha_trace[i]));
    if (std::fabs(alpha_trace[i]) > model::deg2rad(0.5)) last_above = (i + 1) * dt;
    if (i + last_s >= alpha_trace.size()) {
      lo = std::min(lo, alpha_trace[i]);
      hi = std::max(hi, alpha_trace[i]);
    }
  }
  std::cerr << "closed loop: " << nmpc::to_string(tuned.ocp.formulation) << ", Q_u "
            << tuned.ocp.Q_u << ", hessian " << nmpc::to_string(tuned.hessian) << ", peak |alpha| "
            << model::rad2deg(peak) << " deg, last 1 s alpha amplitude "
            << model::rad2deg(0.5 * (hi - lo)) << " deg, |alpha| last above 0.5 deg at "
            << last_above << " s, loop failures " << loop.failures << "\n";

  // A fresh solver with options o over the recorded states, warm-started in sequence as in the
  // loop; each solve's wall time (Plan::solve_ms) and thread CPU time.
  auto solve_all = [&](const nmpc::SolverOptions& o) {
    Stats st;
    nmpc::Solver solver(params, o);
    for (size_t k = 0; k < states.size(); ++k) {
      const double c0 = thread_cpu_ms();
      const nmpc::Plan& p = solver.solve(states[k], wbar, inputs[k]);
      st.add(p, thread_cpu_ms() - c0);
    }
    return st;
  };
  // 2. Tuned solver.
  const Stats best = solve_all(tuned);
  // 2b. The same with the other getrusage setting (ipopt_clock.cpp), same states, same process.
  Stats other;
  if (!no_clock_pass) {
    nmpc::SolverOptions o = tuned;
    o.quiet_ipopt_clock = !tuned.quiet_ipopt_clock;
    other = solve_all(o);
  }
  // 2c. --against: the other law over the same states, alternating with the first law's solves
  //     (two solvers, each warm-started in sequence as in the loop; no preview for the other).
  Stats first, second;
  if (!against.empty()) {
    nmpc::SolverOptions o = tuned;
    o.ocp.disturbance.law = against == "hold"    ? nmpc::DisturbanceLaw::kHold
                            : against == "decay" ? nmpc::DisturbanceLaw::kDecay
                                                 : nmpc::DisturbanceLaw::kNone;
    nmpc::Solver a(params, tuned), b(params, o);
    for (size_t k = 0; k < states.size(); ++k) {
      double c0 = thread_cpu_ms();
      const nmpc::Plan& pa = a.solve(states[k], wbar, inputs[k]);
      first.add(pa, thread_cpu_ms() - c0);
      nmpc::DisturbanceInput d = inputs[k];
      d.preview = nullptr;
      c0 = thread_cpu_ms();
      const nmpc::Plan& pb = b.solve(states[k], wbar, d);
      second.add(pb, thread_cpu_ms() - c0);
    }
  }
  // 3. Baseline.
  Stats bl;
  if (!no_baseline) bl = solve_all(base);
  auto dump = [](const char* name, const Stats& s) {
    std::cerr << name << ":";
    for (const auto& [k, v] : s.statuses) std::cerr << " " << k << "=" << v;
    std::cerr << ", iterations mean " << s.mean_iters() << " p99 " << s.iter_pct(0.99) << " max "
              << s.iter_pct(1.0) << ", ms median " << s.pct(0.5) << " p99 " << s.pct(0.99)
              << " max " << s.pct(1.0) << "; thread CPU ms median " << s.pct(0.5, true) << " p99 "
              << s.pct(0.99, true) << " max " << s.pct(1.0, true);
    // Least-squares fit of thread CPU time against iterations: fixed cost + cost per iteration.
    double n = 0, si = 0, sc = 0, sii = 0, sic = 0;
    for (size_t k = 0; k < s.iters.size(); ++k) {
      n += 1;
      si += s.iters[k];
      sc += s.cpu[k];
      sii += 1.0 * s.iters[k] * s.iters[k];
      sic += s.iters[k] * s.cpu[k];
    }
    const double den = n * sii - si * si;
    if (den > 0) {
      const double b = (n * sic - si * sc) / den;
      std::cerr << "; CPU fit " << (sc - b * si) / n << " ms + " << b << " ms/iteration";
    }
    std::cerr << "\n";
  };
  dump(tuned.quiet_ipopt_clock ? "tuned" : "tuned (kernel getrusage)", best);
  if (!no_clock_pass) {
    dump(tuned.quiet_ipopt_clock ? "tuned, kernel getrusage" : "tuned, quiet getrusage", other);
  }
  if (!no_baseline) dump("baseline", bl);
  if (!against.empty()) {
    dump((law + ", alternating").c_str(), first);
    dump((against + ", alternating").c_str(), second);
  }

  nlohmann::json j = {{"solves", best.ms.size()},
                      {"horizon", tuned.ocp.horizon},
                      {"median_ms", best.pct(0.5)},
                      {"p90_ms", best.pct(0.9)},
                      {"p99_ms", best.pct(0.99)},
                      {"max_ms", best.pct(1.0)},
                      {"cpu_median_ms", best.pct(0.5, true)},
                      {"cpu_p99_ms", best.pct(0.99, true)},
                      {"mean_iterations", best.mean_iters()},
                      {"p99_iterations", best.iter_pct(0.99)},
                      {"max_iterations", best.iter_pct(1.0)},
                      {"failures", best.failures},
                      {"loop_peak_alpha_deg", model::rad2deg(peak)},
                      {"loop_lco_alpha_deg", model::rad2deg(0.5 * (hi - lo))},
                      {"disturbance", nmpc::to_string(tuned.ocp.disturbance.law)}};
  // How well each law would have foreseen this run's disturbance (disturbance_laws.hpp).
  j["law_errors"] = laws.errors(per_tick, tuned.ocp.horizon, g.end_s() + 0.1);
  if (!no_baseline) {
    // The reference measured in this run (first-implementation solver, configuration's N).
    j["baseline"] = {{"horizon", base.ocp.horizon},
                     {"median_ms", bl.pct(0.5)},
                     {"p99_ms", bl.pct(0.99)},
                     {"cpu_median_ms", bl.pct(0.5, true)},
                     {"cpu_p99_ms", bl.pct(0.99, true)}};
    j["median_ratio_to_baseline"] = best.pct(0.5) / bl.pct(0.5);
    j["p99_ratio_to_baseline"] = best.pct(0.99) / bl.pct(0.99);
  }
  if (!no_clock_pass) {
    const char* tag = tuned.quiet_ipopt_clock ? "kernel_clock" : "quiet_clock";
    j[std::string(tag) + "_median_ms"] = other.pct(0.5);
    j[std::string(tag) + "_p99_ms"] = other.pct(0.99);
  }
  if (!no_baseline) {
    j["baseline_median_ms"] = bl.pct(0.5);
    j["speedup_median"] = bl.pct(0.5) / best.pct(0.5);
  }
  if (!against.empty()) {
    auto figures = [](const Stats& s) {
      return nlohmann::json{{"median_ms", s.pct(0.5)},
                            {"p99_ms", s.pct(0.99)},
                            {"max_ms", s.pct(1.0)},
                            {"cpu_median_ms", s.pct(0.5, true)},
                            {"cpu_p99_ms", s.pct(0.99, true)},
                            {"cpu_max_ms", s.pct(1.0, true)},
                            {"mean_iterations", s.mean_iters()},
                            {"failures", s.failures}};
    };
    j["alternating"] = {{law, figures(first)},
                        {against, figures(second)},
                        {"median_ratio", first.pct(0.5) / second.pct(0.5)},
                        {"p99_ratio", first.pct(0.99) / second.pct(0.99)},
                        {"cpu_median_ratio", first.pct(0.5, true) / second.pct(0.5, true)},
                        {"cpu_p99_ratio", first.pct(0.99, true) / second.pct(0.99, true)}};
  }
  std::cout << j.dump() << std::endl;
  return best.failures == 0 ? 0 : 1;
}
