// The measurements behind the INDI filter default and the sensor-noise section of docs/indi.md.
// Not a test: it asserts nothing, it prints tables. Run:
//   build/bin/indi_filter_study filters [duration_s]   (parts A-C, about a second)
//   build/bin/indi_filter_study closed [duration_s]    (part D, with the NMPC: minutes)
//
// A. Per candidate filter (order, cutoff, damping):
//    - k_u max: the largest tracking gain for which INDI's inner loop (60 rad/s actuator, command
//      held 10 ms, filtered flap deflection fed back by eq. 23) is stable, from the spectral
//      radius of its exact linear tick map (the estimate w does not depend on beta, see
//      docs/indi.md, so the loop is the actuator and the filter alone);
//    - the filter's gain and lag at 2 Hz (the gust), its 2 % settling time;
//    - the noise the estimate w_alpha carries per unit of sensor noise on each state (wing at
//      rest, filter and estimator on white noise).
// B. INDI alone (NMPC plan held at zero) on the plant of libs/sim with the G = 4 m/s gust, for
//    several sensor-noise levels: peak pitch, LCO amplitude, time above 20 deg, the offline
//    supremum of |w_res_alpha| (eq. 15), the online bound (eq. 16) mean and max, and the share
//    of saturated commands.
// C. The same without a gust: the floor noise alone puts under the online bound.
// D. The schemes closed with the NMPC stage, in the lockstep order of architecture.md (what
//    StagedScheme is to do), G = 4 m/s: the offline identification of wbar from each run's
//    predicted-versus-real pitch (eq. 21, the steps each plan is applied over), and the figures
//    summary.json is to report.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "gustguard/bound/identification.hpp"
#include "gustguard/bound/sliding_supremum.hpp"
#include "gustguard/indi/disturbance_estimator.hpp"
#include "gustguard/indi/sensor_filter.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/sim/plant.hpp"

using namespace gustguard;
using model::kPi;

namespace {

struct Candidate {
  int order;
  double cutoff_hz, damping;
};

// The scenario default (2, 50 Hz, zeta 1) among others.
const Candidate kCandidates[] = {
    {2, 10.0, 0.7071}, {2, 20.0, 0.7071}, {2, 30.0, 0.7071}, {2, 50.0, 0.7071}, {2, 70.0, 0.7071},
    {2, 20.0, 1.0},    {2, 30.0, 1.0},    {2, 40.0, 1.0},    {2, 50.0, 1.0},    {2, 40.0, 1.2},
    {2, 20.0, 2.0},    {1, 20.0, 0.0},    {1, 50.0, 0.0}};

// Spectral radius of the inner loop's tick map for gain k_u: state [beta, y_f, v_f] at a tick
// (after the filter took that tick's sample), command u = -k_u y_f (deviation from beta_d; eq. 23
// linearised, du tanh(X / du) ~ X), held over ten 1 ms RK4 steps of beta' = wc (u - beta), the
// filter fed every sample.
double loop_radius(const indi::SensorFilter& f, double wc, double k_u) {
  const double dt = f.config().dt_s;
  const double z = -wc * dt;
  const double r = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;  // RK4, linear
  const Eigen::Matrix2d& P = f.transition();
  const Eigen::Vector2d& Q = f.input_gain();
  Eigen::Matrix3d M;  // columns: the tick map applied to unit beta, y, v
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d s = Eigen::Vector3d::Unit(j);
    double beta = s[0];
    Eigen::Vector2d zf(s[1], f.config().order == 2 ? s[2] : 0.0);
    const double u = -k_u * zf[0];
    for (int n = 0; n < 10; ++n) {
      const double b1 = beta + (u - beta) * (1.0 - r);
      zf = P * zf + Q * (beta + b1);
      if (f.config().order == 1) zf[1] = 0.0;
      beta = b1;
    }
    M.col(j) << beta, zf[0], zf[1];
  }
  return M.eigenvalues().cwiseAbs().maxCoeff();
}

double max_stable_gain(const indi::SensorFilter& f, double wc) {
  double k = 0.0;
  for (double kk = 0.01; kk <= 20.0; kk += 0.01) {
    if (loop_radius(f, wc, kk) >= 1.0) break;
    k = kk;
  }
  return k;
}

// Std of w_alpha [rad/s^2] at 100 Hz with white noise of std sigma on state i only, wing at rest.
double noise_gain(const Candidate& c, const model::Params& p, int i, double sigma) {
  indi::SensorFilter f(indi::FilterConfig{c.order, c.cutoff_hz, c.damping, 1e-3});
  const indi::DisturbanceEstimator est(p);
  std::mt19937_64 rng(7 + static_cast<unsigned>(i));
  std::normal_distribution<double> n01(0.0, 1.0);
  double s2 = 0.0;
  long n = 0;
  for (int k = 0; k < 200000; ++k) {
    model::State x = model::State::Zero();
    x[i] = sigma * n01(rng);
    f.update(x);
    if (k >= 1000 && k % 10 == 0) {
      const double w = est.estimate(f.x(), f.xdot())[1];
      s2 += w * w;
      ++n;
    }
  }
  return std::sqrt(s2 / static_cast<double>(n));
}

struct LoopFigures {
  double peak_deg = 0, lco_deg = 0, above_s = 0, res_sup = 0, wbar_mean = 0, wbar_max = 0;
  double sat_share = 0, w_alpha_sup = 0;
  double beta_rms_deg = 0;  // true flap deflection over the last second [deg]
};

LoopFigures indi_alone(const Candidate& c, double gust_mps, double noise_scale, double duration,
                       const std::array<double, model::kNx>& noise_ref) {
  scenario::Scenario s;
  s.params = model::load_params("paper");
  s.controller.scheme = "indi_robust_nmpc";
  s.controller.wbar_online = true;
  s.gust = model::Gust{gust_mps, 2.0, 0.0};
  s.duration_s = duration;
  s.indi.filter_order = c.order;
  s.indi.filter_cutoff_hz = c.cutoff_hz;
  s.indi.filter_damping = c.damping;
  for (int i = 0; i < model::kNx; ++i) s.sensors.noise_std[i] = noise_scale * noise_ref[i];
  s.sensors.seed = 11;
  sim::Plant plant(s);
  auto indi_stage = scheme::make_indi_stage(s);
  auto bound_stage = scheme::make_bound_stage(s);
  nmpc::Plan plan;
  plan.status = nmpc::SolveStatus::kSuccess;
  plan.horizon = 15;
  for (model::State& x : plan.x) x.setZero();  // Plan's x{} leaves Eigen vectors unset
  LoopFigures r;
  const long n = std::lround(duration / s.dt_s);
  double beta_c = 0.0, lo = 1e9, hi = -1e9;
  long ticks = 0, sat = 0, nb = 0, nrms = 0;
  for (long seq = 0; seq <= n; ++seq) {
    const double t = plant.time();
    const double a = model::rad2deg(plant.truth()[model::kAlpha]);
    r.peak_deg = std::max(r.peak_deg, std::fabs(a));
    if (std::fabs(a) > 20.0) r.above_s += s.dt_s;
    if (t >= duration - 1.0) {
      lo = std::min(lo, a);
      hi = std::max(hi, a);
      const double b = model::rad2deg(plant.truth()[model::kBeta]);
      r.beta_rms_deg += b * b;
      ++nrms;
    }
    indi_stage->on_sample(seq, t, plant.measured());
    if (seq % 10 == 0) {
      scheme::ResidueSample res;
      const scheme::CommandSample cmd = indi_stage->command({seq / 10, seq}, &plan, 0, &res);
      beta_c = cmd.beta_c;
      ++ticks;
      sat += cmd.saturated;
      if (res.valid) {
        r.res_sup = std::max(r.res_sup, std::fabs(res.w_res_alpha));
        r.w_alpha_sup = std::max(r.w_alpha_sup, std::fabs(res.w_alpha));
      }
      const scheme::BoundSample b = bound_stage->on_residue(res);
      r.wbar_mean += b.wbar;
      r.wbar_max = std::max(r.wbar_max, b.wbar);
      ++nb;
    }
    if (seq < n) plant.step(beta_c);
  }
  r.lco_deg = 0.5 * (hi - lo);
  r.beta_rms_deg = std::sqrt(r.beta_rms_deg / static_cast<double>(std::max(1L, nrms)));
  r.wbar_mean /= static_cast<double>(nb);
  r.sat_share = static_cast<double>(sat) / static_cast<double>(ticks);
  return r;
}

struct ClosedFigures {
  double peak_deg = 0, lco_deg = 0, above_s = 0, res_sup = 0, w_sup = 0, wbar_mean = 0;
  double wbar_max = 0, sat_share = 0, wbar_identified = 0, worst_tau = 0;
  double wbar_used = 0;  // mean over solves of the wbar the tightening used [rad/s^2]
  long solves = 0, unusable = 0, fallbacks = 0;
};

// One run of a closed-loop scheme, in the lockstep order: indi filters every sample; at tick k
// the worker solves (on its ticks) from the measured state with the bound of tick k-1 (online)
// or the offline wbar; indi commands from the newest plan at its age; the bound monitor folds
// the residue in.
ClosedFigures closed_loop(const std::string& scheme, int period, double wbar, bool online,
                          double gust_mps, double duration, double noise_scale,
                          const std::array<double, model::kNx>& noise_ref) {
  scenario::Scenario s;
  s.params = model::load_params("paper");
  s.controller.scheme = scheme;
  s.controller.nmpc_period_ticks = period;
  s.controller.wbar = wbar;
  s.controller.wbar_online = online;
  s.gust = model::Gust{gust_mps, 2.0, 0.0};
  s.duration_s = duration;
  for (int i = 0; i < model::kNx; ++i) s.sensors.noise_std[i] = noise_scale * noise_ref[i];
  sim::Plant plant(s);
  auto nmpc_stage = scheme::make_nmpc_stage(s);
  auto indi_stage = scheme::make_indi_stage(s);
  auto bound_stage = scheme::make_bound_stage(s);
  bound::DeviationCollector dev(s.controller.nmpc.step_s, period);
  nmpc::Plan plan;  // newest plan (copied: the stage's reference is overwritten by its next solve)
  bool have_plan = false;
  double bound_prev = bound_stage->initial();  // bound k-1
  ClosedFigures r;
  const long n = std::lround(duration / s.dt_s);
  double beta_c = 0.0, lo = 1e9, hi = -1e9;
  long ticks = 0, sat = 0;
  for (long seq = 0; seq <= n; ++seq) {
    const double t = plant.time();
    const double a = model::rad2deg(plant.truth()[model::kAlpha]);
    r.peak_deg = std::max(r.peak_deg, std::fabs(a));
    if (std::fabs(a) > 20.0) r.above_s += s.dt_s;
    if (t >= duration - 1.0) {
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    indi_stage->on_sample(seq, t, plant.measured());
    if (seq % 10 == 0) {
      const long k = seq / 10;
      dev.add_measurement(k, plant.truth()[model::kAlpha]);
      if (nmpc_stage->solves_at(k)) {
        plan = nmpc_stage->solve({k, seq, t}, plant.measured(), online ? bound_prev : wbar);
        have_plan = true;
        ++r.solves;
        r.wbar_used += plan.wbar;
        if (plan.usable()) {
          double alpha[nmpc::kMaxHorizon];
          for (int i = 1; i <= plan.horizon; ++i) alpha[i - 1] = plan.x[i][model::kAlpha];
          dev.add_plan(k, alpha, plan.horizon);
        } else {
          ++r.unusable;
        }
      }
      scheme::ResidueSample res;
      const int age = have_plan ? static_cast<int>(k - plan.tick) : 0;
      const scheme::CommandSample cmd =
          indi_stage->command({k, seq}, have_plan ? &plan : nullptr, age, &res);
      beta_c = cmd.beta_c;
      ++ticks;
      sat += cmd.saturated;
      r.fallbacks += cmd.fallback;
      if (res.valid) {
        r.res_sup = std::max(r.res_sup, std::fabs(res.w_res_alpha));
        r.w_sup = std::max(r.w_sup, std::fabs(res.w_alpha));
      }
      const scheme::BoundSample b = bound_stage->on_residue(res);
      bound_prev = b.wbar;
      r.wbar_mean += b.wbar;
      r.wbar_max = std::max(r.wbar_max, b.wbar);
    }
    if (seq < n) plant.step(beta_c);
  }
  r.lco_deg = 0.5 * (hi - lo);
  r.wbar_mean /= static_cast<double>(ticks);
  r.wbar_used /= static_cast<double>(std::max(1L, r.solves));
  r.sat_share = static_cast<double>(sat) / static_cast<double>(ticks);
  const bound::Identification id =
      bound::identify_wbar(dev.deviations(), s.controller.tightening.lipschitz);
  r.wbar_identified = id.wbar;
  r.worst_tau = id.worst.tau_s;
  return r;
}

void print_closed(const char* label, const ClosedFigures& r) {
  std::printf(
      "%-36s | %7.2f %7.3f %7.3f | %8.1f %8.1f | %8.1f %8.1f %8.1f | %5.3f | %8.1f %5.0f "
      "| %4ld %3ld %3ld\n",
      label, r.peak_deg, r.lco_deg, r.above_s, r.w_sup, r.res_sup, r.wbar_used, r.wbar_mean,
      r.wbar_max, r.sat_share, r.wbar_identified, 1e3 * r.worst_tau, r.solves, r.unusable,
      r.fallbacks);
  std::fflush(stdout);
}

void part_d(double duration, const std::array<double, model::kNx>& noise_ref) {
  std::printf(
      "\nD. Closed loop with the NMPC stage, G = 4 m/s, %.1f s, no noise unless said. "
      "wbar_id: offline identification (eq. 21) from this run, tau of its worst "
      "deviation\n",
      duration);
  std::printf("%-36s | %7s %7s %7s | %8s %8s | %8s %8s %8s | %5s | %8s %5s | %4s %3s %3s\n",
              "scheme", "peak_dg", "lco_dg", "t>20_s", "w_a_sup", "wres_sup", "wbar_use",
              "bnd_mean", "bnd_max", "sat", "wbar_id", "taums", "solv", "bad", "fb");
  const ClosedFigures n15 = closed_loop("nmpc", 15, 0.0, false, 4.0, duration, 0.0, noise_ref);
  print_closed("nmpc, plan every 15 ticks", n15);
  const ClosedFigures n1 = closed_loop("nmpc", 1, 0.0, false, 4.0, duration, 0.0, noise_ref);
  print_closed("nmpc, 100 Hz", n1);
  const ClosedFigures r1 =
      closed_loop("robust_nmpc", 1, n1.wbar_identified, false, 4.0, duration, 0.0, noise_ref);
  print_closed("robust_nmpc, wbar = nmpc's wbar_id", r1);
  const ClosedFigures i1 =
      closed_loop("indi_robust_nmpc", 1, n1.wbar_identified, false, 4.0, duration, 0.0, noise_ref);
  print_closed("indi_robust_nmpc, wbar = nmpc's", i1);
  const ClosedFigures i2 =
      closed_loop("indi_robust_nmpc", 1, i1.wbar_identified, false, 4.0, duration, 0.0, noise_ref);
  print_closed("indi_robust_nmpc, wbar = its own", i2);
  const ClosedFigures io =
      closed_loop("indi_robust_nmpc", 1, 0.0, true, 4.0, duration, 0.0, noise_ref);
  print_closed("indi_robust_nmpc, online", io);
  std::printf(
      "\n   wbar_id per gust amplitude (paper 5.1: the largest over the gusts) [rad/s^2]\n");
  for (double G : {1.0, 2.0, 3.0, 4.0}) {
    const ClosedFigures a = closed_loop("nmpc", 15, 0.0, false, G, duration, 0.0, noise_ref);
    const ClosedFigures b = closed_loop("nmpc", 1, 0.0, false, G, duration, 0.0, noise_ref);
    const ClosedFigures c =
        closed_loop("indi_robust_nmpc", 1, 0.0, true, G, duration, 0.0, noise_ref);
    std::printf(
        "   G = %.0f m/s: nmpc 15 ticks %7.1f (peak %5.2f deg) | nmpc 100 Hz %7.1f (peak %5.2f) "
        "| indi_robust_nmpc online %7.1f (peak %5.2f, w_res_sup %7.1f)\n",
        G, a.wbar_identified, a.peak_deg, b.wbar_identified, b.peak_deg, c.wbar_identified,
        c.peak_deg, c.res_sup);
  }
  std::printf("\n");
  for (double scale : {1.0, 3.0, 10.0}) {
    const ClosedFigures x =
        closed_loop("indi_robust_nmpc", 1, 0.0, true, 4.0, duration, scale, noise_ref);
    const std::string label = "indi_robust_nmpc, online, noise x" + std::to_string(int(scale));
    print_closed(label.c_str(), x);
  }
}
}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "filters";
  const double duration = argc > 2 ? std::atof(argv[2]) : 5.0;
  const model::Params p = model::load_params("paper");
  // Reference sensor noise (1 sigma): 0.1 mm plunge, 0.06 deg pitch, 1 mm/s plunge rate,
  // 0.57 deg/s pitch rate, 0.06 deg flap: a laser displacement sensor, encoders and a rate gyro.
  const std::array<double, model::kNx> noise_ref = {1e-4, 1e-3, 1e-3, 1e-2, 1e-3};
  if (what == "closed") {
    part_d(duration, noise_ref);
    return 0;
  }

  std::printf(
      "A. Filter candidates (1 kHz, Tustin). k_u max: largest stable eq. 23 gain; gain/lag "
      "at 2 Hz; t_s: 2 %% settling bound;\n   sigma(w_alpha) [rad/s^2] at 100 Hz per "
      "reference noise on h, alpha, hdot, alphadot, beta, and all together\n");
  std::printf("%5s %6s %6s | %6s | %6s %7s | %6s | %8s %8s %8s %8s %8s %8s\n", "order", "fc_Hz",
              "zeta", "k_umax", "|H|2Hz", "lag_ms", "t_s_ms", "h", "alpha", "hdot", "alphadot",
              "beta", "all");
  for (const Candidate& c : kCandidates) {
    const indi::SensorFilter f(indi::FilterConfig{c.order, c.cutoff_hz, c.damping, 1e-3});
    const std::complex<double> H = f.response(2.0);
    double all2 = 0.0;
    double per[model::kNx];
    for (int i = 0; i < model::kNx; ++i) {
      per[i] = noise_gain(c, p, i, noise_ref[i]);
      all2 += per[i] * per[i];
    }
    std::printf(
        "%5d %6.1f %6.3f | %6.2f | %6.4f %7.2f | %6.1f | %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f\n",
        c.order, c.cutoff_hz, c.order == 2 ? c.damping : 0.0, max_stable_gain(f, p.w_c),
        std::abs(H), -1e3 * std::arg(H) / (4.0 * kPi), 1e3 * f.settling_time_s(0.02), per[0],
        per[1], per[2], per[3], per[4], std::sqrt(all2));
  }

  std::printf(
      "\nB. INDI alone (plan held at zero), G = 4 m/s, %.1f s, k_u = 4; noise = scale x "
      "reference. sup: over valid residues [rad/s^2]\n",
      duration);
  std::printf("%5s %6s %6s %5s | %7s %7s %7s | %9s %9s | %9s %9s | %6s\n", "order", "fc_Hz", "zeta",
              "noise", "peak_dg", "lco_dg", "t>20_s", "w_a_sup", "w_res_sup", "wbar_mean",
              "wbar_max", "sat");
  for (const Candidate& c : kCandidates) {
    for (double scale : {0.0, 1.0, 3.0, 10.0}) {
      const LoopFigures r = indi_alone(c, 4.0, scale, duration, noise_ref);
      std::printf("%5d %6.1f %6.3f %5.0f | %7.2f %7.3f %7.3f | %9.1f %9.1f | %9.2f %9.1f | %6.3f\n",
                  c.order, c.cutoff_hz, c.order == 2 ? c.damping : 0.0, scale, r.peak_deg,
                  r.lco_deg, r.above_s, r.w_alpha_sup, r.res_sup, r.wbar_mean, r.wbar_max,
                  r.sat_share);
    }
  }

  std::printf(
      "\nC. INDI alone, no gust, wing at rest: what noise alone does to the online bound; "
      "beta_rms [deg]: the flap over the last second\n");
  std::printf("%5s %6s %6s %5s | %9s %9s %9s | %6s %8s\n", "order", "fc_Hz", "zeta", "noise",
              "w_res_sup", "wbar_mean", "wbar_max", "sat", "beta_rms");
  for (const Candidate& c : kCandidates) {
    for (double scale : {0.1, 1.0, 3.0, 10.0}) {
      const LoopFigures r = indi_alone(c, 0.0, scale, duration, noise_ref);
      std::printf("%5d %6.1f %6.3f %5.1f | %9.3f %9.3f %9.3f | %6.3f %8.3f\n", c.order, c.cutoff_hz,
                  c.order == 2 ? c.damping : 0.0, scale, r.res_sup, r.wbar_mean, r.wbar_max,
                  r.sat_share, r.beta_rms_deg);
    }
  }
  return 0;
}
