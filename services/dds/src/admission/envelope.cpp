#include "gustguard/dds/admission/envelope.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::dds {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Peaks of one simulated run of the true wing (gust included) from the scenario's initial state.
struct Peaks {
  std::array<double, model::kNx> x{};
  // What the NMPC's nominal model (no gust) predicts over a horizon from the states of the run:
  // it runs far past the wing (alphadot 18 rad/s predicted where the wing reaches 4.4), since the
  // gust the wing is in is missing from it.
  std::array<double, model::kNx> predicted{};
  std::array<double, 2> w{};  // |accel - f_accel - g beta|: the disturbance INDI estimates
  // max |d[h'', alpha''] / dx_j|: how sensor noise on x_j reaches INDI's estimate.
  std::array<std::array<double, model::kNx>, 2> dacc{};
  bool finite = true;
};

// The flap histories tried: none, held at either limit, bang-bang in phase with the pitch rate
// through the flap's pitch effectiveness g_alpha (it pumps energy into pitch) and with the plunge
// rate through g_h, and a sine near the limit cycle's frequency.
enum class Flap { kZero, kUp, kDown, kPumpPitch, kPumpPlunge, kSine };

// The nominal predictions from x over the worker's horizon, the flap held at either limit or
// centred (the extremes of what an input sequence can do), into `peak`.
void predict(const scenario::Scenario& s, const model::WingModel& wm, const model::State& x0,
             std::array<double, model::kNx>* peak) {
  const auto& n = s.controller.nmpc;
  const int steps = std::clamp(n.horizon_steps, 1, nmpc::kMaxHorizon) * std::max(1, n.rk4_substeps);
  const double h = n.step_s / std::max(1, n.rk4_substeps);
  const model::Gust none{0.0, 1.0, 0.0};
  for (double u : {-s.params.beta_max, 0.0, s.params.beta_max}) {
    model::State x = x0;
    for (int k = 0; k < steps && x.allFinite(); ++k) {
      x = model::rk4_step(wm, x, u, 0.0, h, none);
      for (int i = 0; i < model::kNx; ++i) (*peak)[i] = std::max((*peak)[i], std::fabs(x[i]));
    }
  }
}

// `plant` is what the wing does (the scenario's plant parameters), `wm` the controllers' model:
// INDI's disturbance is the plant's acceleration less the model's, and plans predict with the
// model.
Peaks simulate(const scenario::Scenario& s, const model::WingModel& plant,
               const model::WingModel& wm, Flap flap) {
  const double bm = plant.params().beta_max;
  const long ticks_per_period = std::max(1L, std::lround(s.controller.control_period_s / s.dt_s));
  const Eigen::Vector2d& g = wm.g_accel();
  // Long enough for a pumped limit cycle to settle (the peaks of the paper set's G = 4 m/s
  // worst cases are the same after 5, 10 and 60 s), and the whole scenario.
  const double duration = std::clamp(s.duration_s, 10.0, 60.0);
  const long n = std::lround(duration / s.dt_s);
  Peaks p;
  model::State x = s.initial_state;
  model::StateJacobian A;
  model::InputJacobian B;
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * s.dt_s;
    double u = 0.0;
    switch (flap) {
      case Flap::kZero:
        break;
      case Flap::kUp:
        u = bm;
        break;
      case Flap::kDown:
        u = -bm;
        break;
      case Flap::kPumpPitch:
        u = g[1] * x[model::kAlphadot] >= 0.0 ? bm : -bm;
        break;
      case Flap::kPumpPlunge:
        u = g[0] * x[model::kHdot] >= 0.0 ? bm : -bm;
        break;
      case Flap::kSine:
        // [Hz] the lightly damped mode at the origin, -0.338 +/- 11.670j rad/s (docs/model.md)
        u = bm * std::sin(2.0 * kPi * 1.9 * t);
        break;
    }
    const double gw = s.gust.velocity(t);
    const Eigen::Vector2d acc = plant.accel(x, gw);
    const Eigen::Vector2d w = acc - wm.f_accel(x) - g * x[model::kBeta];
    wm.derivative(x, u, gw, &A, &B);
    for (int r = 0; r < 2; ++r) {
      p.w[r] = std::max(p.w[r], std::fabs(w[r]));
      for (int j = 0; j < model::kNx; ++j)
        p.dacc[r][j] = std::max(p.dacc[r][j], std::fabs(A(model::kHdot + r, j)));
    }
    for (int i = 0; i < model::kNx; ++i) p.x[i] = std::max(p.x[i], std::fabs(x[i]));
    // Every fifth tick: the horizons (0.15 s in the paper's setup) overlap, and the margin
    // covers a start between them.
    if (s.closed_loop() && k % (5 * ticks_per_period) == 0) predict(s, wm, x, &p.predicted);
    if (!x.allFinite() || !w.allFinite()) {
      p.finite = false;
      return p;
    }
    if (k < n) x = model::rk4_step(plant, x, u, t, s.dt_s, s.gust);
  }
  return p;
}

// Everything an envelope holds that does not come from the simulation.
void fill_configured(const scenario::Scenario& s, Envelope* e) {
  e->beta_max = std::max(s.params.beta_max, s.plant_params().beta_max) * (1.0 + 1e-9);
  e->gust_max = s.gust.amplitude_mps * (1.0 + 1e-12);
  e->pitch_limit = s.controller.tightening.limit_deg * kPi / 180.0 * (1.0 + 1e-9);
  e->dt_s = s.dt_s;
  e->horizon = std::clamp(s.controller.nmpc.horizon_steps, 1, nmpc::kMaxHorizon);
  e->step_s = s.controller.nmpc.step_s;
  e->max_iterations = s.controller.nmpc.max_iterations;
  e->window_fill_max = std::lround(s.bound.window_s / s.controller.control_period_s) + 1;
  if (s.sensors.gust_preview.on) {
    const model::GustSensorConfig g = scenario::gust_sensor_config(s);
    e->preview = true;
    e->preview_lead_s = g.lead_s;
    e->preview_first_sample = model::GustSensor(g, s.gust, s.dt_s).first_sample();
    // The lag stays within the gust's range; the noise within kNoiseSigmas deviations.
    e->preview_gust_max = s.gust.amplitude_mps * (1.0 + 1e-12) + kNoiseSigmas * g.noise_std_mps;
  }
}

}  // namespace

Envelope Envelope::loose(const scenario::Scenario& s) {
  Envelope e;
  e.truth = {100.0, 10.0, 1.0e3, 1.0e4, 10.0};  // [m, rad, m/s, rad/s, rad]
  e.measured = e.truth;
  e.prediction = e.truth;
  e.disturbance = {1.0e7, 1.0e7};
  e.residue = e.disturbance;
  e.beta_d_max = 1.0e7;
  e.wbar_max = 1.0e7;
  fill_configured(s, &e);
  return e;
}

Envelope envelope_of(const scenario::Scenario& s) {
  const model::WingModel wm(s.params);
  const model::WingModel plant(s.plant_params());
  Peaks worst;
  for (Flap f :
       {Flap::kZero, Flap::kUp, Flap::kDown, Flap::kPumpPitch, Flap::kPumpPlunge, Flap::kSine}) {
    const Peaks p = simulate(s, plant, wm, f);
    bool finite = p.finite;
    for (double v : p.predicted) finite = finite && std::isfinite(v);
    if (!finite) {
      Envelope e = Envelope::loose(s);
      e.diverged = true;
      e.why = fmt::format(
          "the wing's worst case under this scenario does not stay finite (flap history {}): "
          "samples are held to the loose envelope only",
          static_cast<int>(f));
      return e;
    }
    for (int i = 0; i < model::kNx; ++i) {
      worst.x[i] = std::max(worst.x[i], p.x[i]);
      worst.predicted[i] = std::max(worst.predicted[i], p.predicted[i]);
    }
    for (int r = 0; r < 2; ++r) {
      worst.w[r] = std::max(worst.w[r], p.w[r]);
      for (int j = 0; j < model::kNx; ++j)
        worst.dacc[r][j] = std::max(worst.dacc[r][j], p.dacc[r][j]);
    }
  }

  Envelope e;
  fill_configured(s, &e);
  const auto& sigma = s.sensors.noise_std;
  const double bm = std::max(s.params.beta_max, plant.params().beta_max);
  for (int i = 0; i < model::kNx; ++i) {
    e.truth[i] = kEnvelopeMargin * worst.x[i];
    if (i == model::kBeta) {
      // The flap follows a first-order lag to a clamped command: it stays within its limit (and
      // within its initial deflection); 1 % for rounding.
      e.truth[i] = 1.01 * std::max(worst.x[i], bm);
    }
    e.measured[i] = e.truth[i] + kNoiseSigmas * sigma[i];
    // A plan starts from a measured state (x*_0) and predicts with the nominal model.
    e.prediction[i] = i == model::kBeta
                          ? e.measured[i]
                          : std::max(e.measured[i], kEnvelopeMargin * worst.predicted[i]);
  }
  // INDI's estimate differentiates the filtered measurement (a gain of at most wn on the noise of
  // a rate) and evaluates the nominal model at it (the noise through d accel / dx).
  const double wn = 2.0 * kPi * s.indi.filter_cutoff_hz;
  const Eigen::Vector2d& g = wm.g_accel();
  for (int r = 0; r < 2; ++r) {
    double noise = wn * sigma[model::kHdot + r] + std::fabs(g[r]) * sigma[model::kBeta];
    for (int j = 0; j < model::kNx; ++j) noise += worst.dacc[r][j] * sigma[j];
    e.disturbance[r] = kEnvelopeMargin * worst.w[r] + kNoiseSigmas * noise;
    // w_res = w + g (beta_f - beta_ref): the flap's two deflections each within the measured one.
    e.residue[r] = e.disturbance[r] + std::fabs(g[r]) * 2.0 * e.measured[model::kBeta];
  }
  // beta_d = beta_ref - g'w / g'g, and |g'w / g'g| <= |w| / |g|.
  e.beta_d_max = e.measured[model::kBeta] +
                 std::hypot(e.disturbance[0], e.disturbance[1]) / std::hypot(g[0], g[1]);
  // The online bound is a supremum of |w_res_alpha|; a plan's wbar is that or the offline value.
  e.wbar_max = std::max({e.residue[1], s.controller.wbar, s.bound.initial_wbar});
  return e;
}

}  // namespace gustguard::dds
