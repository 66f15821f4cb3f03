// `--suite flowspeed`: the open-loop LCO amplitude against airspeed, swept up from a small start
// and down from a large one (continuation: each speed starts where the last one ended), the
// linear flutter speed from the eigenvalues at the origin, and every scheme, designed at the
// model's airspeed, flying plants at other airspeeds through the gust. `--suite recovery`: the
// paper's future work, the states outside the tightened constraints from which each scheme
// brings the wing back and removes the LCO, without a gust.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "gustguard/bound/identification.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/study/suite.hpp"
#include "report.hpp"
#include "runner.hpp"

namespace gustguard::study {

using model::deg2rad;
using model::rad2deg;
using nlohmann::json;
using scenario::Scenario;
using namespace detail;

namespace {

// The schemes the two suites fly, by label, with their base scenario in o.scenarios_dir.
const std::vector<std::pair<std::string, std::string>>& flown_schemes() {
  static const std::vector<std::pair<std::string, std::string>> s = {
      {"nmpc", "nmpc_100hz_g4"},
      {"robust_nmpc", "robust_nmpc_g4"},
      {"indi_robust_nmpc_online", "indi_robust_nmpc_online_g4"},
      {"disturbance_aware_nmpc", "disturbance_aware_nmpc_g4"},
      {"indi_robust_nmpc_corrected", "indi_robust_nmpc_corrected_g4"}};
  return s;
}

// Largest real part of the linearisation at rest (flap centred, no gust) at airspeed U.
double growth_rate(model::Params p, double U) {
  p.U = U;
  const model::WingModel wm(p);
  model::StateJacobian A;
  model::InputJacobian B;
  wm.derivative(model::State::Zero(), 0.0, 0.0, &A, &B);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  double m = -1e300;
  for (int i = 0; i < ev.size(); ++i) m = std::max(m, ev[i].real());
  return m;
}

// The flutter speed: where the growth rate of the linearisation crosses zero (bisection).
double flutter_speed(const model::Params& p, double lo, double hi) {
  if (growth_rate(p, lo) >= 0.0 || growth_rate(p, hi) < 0.0) return -1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (growth_rate(p, mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// One continuation branch of the open loop: at each speed in turn, a run of `duration_s` from
// the previous speed's final state; with `restart`, from `start` again while the wing is at rest
// (going up, a wing at rest below the flutter speed would otherwise stay at rest above it); its
// LCO amplitude over the last second.
json branch(Scenario s, const std::vector<double>& speeds, const model::State& start,
            double lco_deg, bool restart) {
  json pts = json::array();
  model::State x0 = start;
  for (double U : speeds) {
    s.plant_parameter_overrides["U"] = U;
    scenario::resolve_parameters(s);
    s.initial_state = x0;
    const sim::Trajectory tr = sim::run(s);
    const sim::Metrics m = sim::compute_metrics(tr);
    const auto& last = tr.rows.back();
    for (int i = 0; i < model::kNx; ++i) x0[i] = last[static_cast<size_t>(1 + i)];
    if (restart && !(m.lco_pitch_amplitude_deg >= lco_deg)) x0 = start;
    pts.push_back({{"U", U},
                   {"lco_pitch_amplitude_deg", m.lco_pitch_amplitude_deg},
                   {"peak_pitch_deg", m.peak_pitch_deg}});
  }
  return pts;
}

std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> v;
  for (double x = lo; x <= hi + 1e-9; x += step) v.push_back(std::round(x * 1e6) / 1e6);
  return v;
}

std::string flowspeed_report(const json& sm) {
  std::string r = "# Flow-speed sweep\n\n";
  r += "Linear flutter speed (the linearisation at rest loses stability): " +
       fmt("%.3f", sm["flutter_speed_mps"]) +
       " m/s. Open loop, no gust: the LCO amplitude "
       "(half the peak-to-peak pitch over the last second of " +
       fmt("%g", sm["branch_s"]) + " s at each speed), continued up from a start at " +
       fmt("%g", sm["small_start_deg"]) + " deg and down from one at " +
       fmt("%g", sm["large_start_deg"]) + " deg.\n\n";
  r += "| U [m/s] | up, from small [deg] | down, from large [deg] |\n|---|---|---|\n";
  const json& up = sm["open_loop"]["up"];
  const json& down = sm["open_loop"]["down"];
  for (const json& u : up) {
    const double U = u["U"];
    double d = -1;
    for (const json& x : down) {
      if (std::fabs(x["U"].get<double>() - U) < 1e-9) d = x["lco_pitch_amplitude_deg"];
    }
    r += "| " + fmt("%g", U) + " | " + fmt("%.3f", u["lco_pitch_amplitude_deg"]) + " | " +
         (d < 0 ? std::string("-") : fmt("%.3f", d)) + " |\n";
  }
  r += "\nLCO onset: " + fmt("%g", sm["onset_up_mps"]) +
       " m/s going up (the lowest speed where the small start grows into the LCO), " +
       fmt("%g", sm["onset_down_mps"]) +
       " m/s coming down (the lowest speed where the LCO persists); between them the wing at rest "
       "and the LCO coexist (the subcritical branch: a gust throws the wing from one to the "
       "other).\n\n";
  r += "Each scheme keeps its model at the paper's " + fmt("%g", sm["model_U_mps"]) +
       " m/s and flies plants at other speeds through the G = " + fmt("%g", sm["gust_mps"]) +
       " m/s gust: LCO amplitude [deg] (peak pitch [deg]).\n\n| scheme |";
  for (const json& U : sm["closed_loop_speeds"]) r += fmt(" %g |", U);
  r += " held from - to [m/s] |\n|---|";
  for (size_t i = 0; i < sm["closed_loop_speeds"].size(); ++i) r += "---|";
  r += "---|\n";
  for (const json& s : sm["schemes"]) {
    r += "| " + s["scheme"].get<std::string>() + " |";
    for (const json& p : s["points"]) {
      r += fmt(" %.3f", p["lco_pitch_amplitude_deg"]);
      r += fmt(" (%.1f) |", p["peak_pitch_deg"]);
    }
    r += s["held_up_to_mps"].is_null()
             ? std::string(" - |\n")
             : fmt(" %g", s["held_from_mps"]) + fmt(" - %g |\n", s["held_up_to_mps"]);
  }
  return r;
}

}  // namespace

json run_flowspeed_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, false);
  Scenario ol = ctx.base.open_loop;
  ol.gust.amplitude_mps = 0.0;
  ol.duration_s = 10.0;  // open loop: cheap (about 60 ms a run), long enough to settle
  const double step = o.quick ? 4.0 : 0.5;
  const std::vector<double> up = grid(4.0, 20.0, step);
  std::vector<double> down(up.rbegin(), up.rend());
  const double small = 0.5, large = 20.0;  // [deg] the branches' starts
  model::State xs = model::State::Zero(), xl = model::State::Zero();
  xs[model::kAlpha] = deg2rad(small);
  xl[model::kAlpha] = deg2rad(large);
  const double lco = 0.05;  // [deg] an LCO
  std::vector<Job> jobs = {
      {"open loop, up from " + fmt("%g", small) + " deg",
       [ol, up, xs, lco] {
         return json{{"points", branch(ol, up, xs, lco, true)}};
       }},
      {"open loop, down from " + fmt("%g", large) + " deg", [ol, down, xl, lco] {
         return json{{"points", branch(ol, down, xl, lco, false)}};
       }}};
  // The schemes at the speeds around the model's.
  // From below the LCO's onset (7.5-8 m/s on the paper set) to well past the flutter speed.
  const std::vector<double> speeds =
      o.quick ? std::vector<double>{13.0, 17.0} : grid(8.0, 30.0, 2.0);
  std::vector<Case> cases;
  for (const auto& [label, file] : flown_schemes()) {
    const Scenario base = scenario::load_scenario(o.scenarios_dir + "/" + file + ".yaml");
    for (double U : speeds) {
      Scenario s = variant(base, label + fmt("_U%g", U), o.gust_mps, o.quick ? 3.0 : o.duration_s);
      s.plant_parameter_overrides["U"] = U;
      scenario::resolve_parameters(s);
      cases.push_back({s.name, s, false, false});
    }
  }
  log("flow-speed sweep: two open-loop branches of " + std::to_string(up.size()) + " speeds, " +
      std::to_string(cases.size()) + " closed-loop runs");
  const std::vector<json> res = run_cases(cases, o, "", log, "flow speed", std::move(jobs));
  const json up_pts = res[cases.size()]["points"], down_pts = res[cases.size() + 1]["points"];
  double onset_up = -1, onset_down = -1;
  for (const json& p : up_pts) {
    if (onset_up < 0 && p["lco_pitch_amplitude_deg"].get<double>() >= lco) onset_up = p["U"];
  }
  for (const json& p : down_pts) {
    if (p["lco_pitch_amplitude_deg"].get<double>() >= lco) onset_down = p["U"];
  }
  json schemes = json::array();
  size_t k = 0;
  for (const auto& [label, file] : flown_schemes()) {
    json pts = json::array();
    std::vector<bool> removed_at;
    for (double U : speeds) {
      const json& sm = res[k++]["summary"];
      const bool removed = sm["lco_pitch_amplitude_deg"].get<double>() < lco;
      pts.push_back({{"U", U},
                     {"lco_pitch_amplitude_deg", sm["lco_pitch_amplitude_deg"]},
                     {"peak_pitch_deg", sm["peak_pitch_deg"]},
                     {"time_above_20deg_s", sm["time_above_20deg_s"]}});
      removed_at.push_back(removed);
    }
    // Held: the speeds around the model's own with the LCO removed at each, as far as they go
    // without a break either way.
    size_t c = 0;
    for (size_t i = 0; i < speeds.size(); ++i) {
      if (std::fabs(speeds[i] - ol.params.U) < std::fabs(speeds[c] - ol.params.U)) c = i;
    }
    json held_lo = nullptr, held_hi = nullptr;
    if (removed_at[c]) {
      size_t lo = c, hi = c;
      while (lo > 0 && removed_at[lo - 1]) --lo;
      while (hi + 1 < speeds.size() && removed_at[hi + 1]) ++hi;
      held_lo = speeds[lo];
      held_hi = speeds[hi];
    }
    schemes.push_back({{"scheme", label},
                       {"points", pts},
                       {"held_from_mps", held_lo},
                       {"held_up_to_mps", held_hi}});
  }
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "flowspeed"},
                  {"flutter_speed_mps", flutter_speed(ol.params, 1.0, 40.0)},
                  {"model_U_mps", ol.params.U},
                  {"gust_mps", o.gust_mps},
                  {"branch_s", ol.duration_s},
                  {"small_start_deg", small},
                  {"large_start_deg", large},
                  {"open_loop", {{"up", up_pts}, {"down", down_pts}}},
                  {"onset_up_mps", onset_up},
                  {"onset_down_mps", onset_down},
                  {"closed_loop_speeds", speeds},
                  {"schemes", schemes},
                  {"wall_s", wall}};
  write_outputs(o, "flowspeed", summary, variant(ctx.base.open_loop, "flowspeed_suite", 0.0, 10.0),
                wall, ctx.run.start, flowspeed_report(summary), log);
  return summary;
}

namespace {

// The step-1 tightened pitch bound of a scheme's scenario at its starting bound [deg].
double step1_bound_deg(const Scenario& s) {
  const auto& t = s.controller.tightening;
  const double wbar = s.controller.wbar_online ? s.bound.initial_wbar : s.controller.wbar;
  const double B = rad2deg(bound::deviation_bound(wbar, t.lipschitz, s.controller.nmpc.step_s));
  return std::max(t.margin_deg, t.limit_deg - B);
}

std::string recovery_report(const json& sm) {
  std::string r = "# Recovery from outside the constraints\n\n";
  r += "No gust; the wing starts at rest in plunge with pitch alpha0 and pitch rate alphadot0 "
       "and flies " +
       fmt("%g", sm["duration_s"]) + " s. Recovered: the LCO removed (under " +
       fmt("%g", sm["lco_removed_deg"]) + " deg over the last second) and the pitch back inside " +
       "the nominal " + fmt("%g", sm["limit_deg"]) +
       " deg limit. The tightened set is |alpha| "
       "below each scheme's step-1 bound.\n\n";
  r += "| scheme | step-1 bound [deg] | starts | outside the tightened set | recovered from "
       "outside | largest |alpha0| recovered [deg] | mean time back inside 20 deg [s] "
       "|\n|---|---|---|---|---|---|---|\n";
  for (const json& s : sm["schemes"]) {
    r += "| " + s["scheme"].get<std::string>() + " | " + fmt("%.2f", s["step1_bound_deg"]) + " | " +
         std::to_string(s["starts"].get<long>()) + " | " +
         std::to_string(s["outside"].get<long>()) + " | " +
         std::to_string(s["recovered_outside"].get<long>()) + " | " +
         fmt("%g", s["largest_alpha0_recovered_deg"]) + " | " +
         fmt("%.3f", s["mean_time_inside_s"]) + " |\n";
  }
  r += "\nPer start (alpha0 [deg], alphadot0 [rad/s]): R recovered, L the LCO kept, X beyond "
       "the limit at the end.\n\n";
  for (const json& s : sm["schemes"]) {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "`" + str + "`:".
    r += '`';
    r += s["scheme"].get<std::string>();
    r += "`:";
    for (const json& p : s["points"]) {
      r += " (" + fmt("%g", p["alpha0_deg"]) + ", " + fmt("%g", p["alphadot0"]) + ") " +
           p["outcome"].get<std::string>() + ";";
    }
    r += "\n\n";
  }
  return r;
}

}  // namespace

json run_recovery_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, false);
  const std::vector<double> alphas =
      o.quick ? std::vector<double>{10.0, 30.0} : grid(0.0, 45.0, 5.0);  // [deg]
  const std::vector<double> rates =
      o.quick ? std::vector<double>{0.0} : grid(-8.0, 8.0, 4.0);  // [rad/s]
  // From 30 deg the INDI-coupled scheme needs about 4.5 s to bring the wing to rest.
  const double duration = o.quick ? 5.0 : 8.0, lco = 0.05;
  std::vector<Job> jobs;
  std::vector<std::pair<std::string, double>> bounds;
  for (const auto& [label, file] : flown_schemes()) {
    Scenario base = scenario::load_scenario(o.scenarios_dir + "/" + file + ".yaml");
    base.gust.amplitude_mps = 0.0;
    base.duration_s = duration;
    bounds.push_back({label, step1_bound_deg(base)});
    for (double a0 : alphas) {
      for (double r0 : rates) {
        Scenario s = base;
        s.name = label + fmt("_a%g", a0) + fmt("_r%g", r0);
        s.initial_state[model::kAlpha] = deg2rad(a0);
        s.initial_state[model::kAlphadot] = r0;
        jobs.push_back({s.name, [s, a0, r0] {
                          const sim::Trajectory tr = sim::run(s);
                          const sim::Metrics m = sim::compute_metrics(tr);
                          const int ca = tr.column("alpha"), ct = tr.column("t");
                          double back = 0.0;  // last time |alpha| was beyond the limit
                          for (const auto& row : tr.rows) {
                            if (std::fabs(rad2deg(row[ca])) > s.controller.tightening.limit_deg)
                              back = row[ct];
                          }
                          return json{{"alpha0_deg", a0},
                                      {"alphadot0", r0},
                                      {"lco_pitch_amplitude_deg", m.lco_pitch_amplitude_deg},
                                      {"peak_pitch_deg", m.peak_pitch_deg},
                                      {"time_inside_s", back},
                                      {"end_alpha_deg", rad2deg(tr.rows.back()[ca])}};
                        }});
      }
    }
  }
  log("recovery: " + std::to_string(jobs.size()) + " runs");
  auto res = run_jobs(jobs, o.workers, [&](int done, int total, const std::string& label) {
    log(fmt("[%3.0f%%] recovery: ", 100.0 * done / total) + label);
  });
  json schemes = json::array();
  size_t k = 0;
  const double limit = ctx.base.open_loop.controller.tightening.limit_deg;
  for (const auto& [label, b1] : bounds) {
    json pts = json::array();
    long outside = 0, rec_out = 0, n = 0;
    double largest = -1, tsum = 0;
    long tn = 0;
    for (double a0 : alphas) {
      for (size_t j = 0; j < rates.size(); ++j) {
        json p = res[k++];
        if (p.contains("error")) throw std::runtime_error(p["error"].get<std::string>());
        const bool kept = p["lco_pitch_amplitude_deg"].get<double>() >= lco;
        const bool beyond = std::fabs(p["end_alpha_deg"].get<double>()) > limit;
        const bool recovered = !kept && !beyond;
        p["outcome"] = recovered ? "R" : (beyond ? "X" : "L");
        const bool out = std::fabs(a0) > b1;
        ++n;
        outside += out ? 1 : 0;
        rec_out += out && recovered ? 1 : 0;
        if (recovered) {
          largest = std::max(largest, std::fabs(a0));
          tsum += p["time_inside_s"].get<double>();
          ++tn;
        }
        pts.push_back(p);
      }
    }
    schemes.push_back({{"scheme", label},
                       {"step1_bound_deg", b1},
                       {"starts", n},
                       {"outside", outside},
                       {"recovered_outside", rec_out},
                       {"largest_alpha0_recovered_deg", largest},
                       {"mean_time_inside_s", tn > 0 ? tsum / static_cast<double>(tn) : 0.0},
                       {"points", pts}});
  }
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "recovery"}, {"duration_s", duration}, {"lco_removed_deg", lco},
                  {"limit_deg", limit},  {"alpha0_deg", alphas},   {"alphadot0", rates},
                  {"schemes", schemes},  {"wall_s", wall}};
  write_outputs(o, "recovery", summary,
                variant(ctx.base.indi_robust_nmpc_online, "recovery", 0.0, duration), wall,
                ctx.run.start, recovery_report(summary), log);
  return summary;
}

}  // namespace gustguard::study
