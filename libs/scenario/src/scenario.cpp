#include "gustguard/scenario/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::scenario {

using config::ConfigError;
using config::ConfigReader;
using config::Range;

namespace {

// The scheme table: every scheme the scenario accepts, and how its own keys are read and
// validated (docs/extending.md). The schemes are built in libs/scheme/src/registry.cpp.
struct SchemeEntry {
  const char* name;
  void (*read_keys)(ConfigReader& r, Scenario& s);
};

void no_keys(ConfigReader&, Scenario&) {}

// pitch_damper: beta_c = -(k_alpha alpha + k_alphadot alphadot), clamped (libs/scheme).
void pitch_damper_keys(ConfigReader& r, Scenario& s) {
  s.scheme_params["k_alpha"] =
      r.number("controller.pitch_damper.k_alpha", 0.5, Range::closed(0.0, 100.0));
  s.scheme_params["k_alphadot"] =
      r.number("controller.pitch_damper.k_alphadot", 0.05, Range::closed(0.0, 100.0));
}

// disturbance_aware_nmpc: the INDI-coupled scheme whose NMPC predicts with INDI's estimate,
// extrapolated by a law (docs/nmpc.md "Disturbance-aware prediction"). gust_preview: the
// prediction sees the scenario's true gust instead, a study's reference that no controller can
// realise.
void disturbance_aware_keys(ConfigReader& r, Scenario& s) {
  NmpcConfig& n = s.controller.nmpc;
  n.disturbance_law = r.string("controller.disturbance_aware_nmpc.law", std::string("hold"),
                               {"hold", "decay", "gust_preview"});
  n.disturbance_decay_s = r.number("controller.disturbance_aware_nmpc.decay_s",
                                   n.disturbance_decay_s, {0.0, 10.0, true, false});
}

// preview_nmpc: the disturbance-aware scheme whose NMPC predicts with a gust sensor's preview
// (sensors.gust_preview) where it reaches and INDI's estimate by the decay law beyond it, or over
// the whole horizon when the preview is stale (docs/nmpc.md "Preview of the gust").
void preview_keys(ConfigReader& r, Scenario& s) {
  NmpcConfig& n = s.controller.nmpc;
  // The one law of the scheme; a manifest's scenario names it.
  n.disturbance_law = r.string("controller.preview_nmpc.law", std::string("preview"), {"preview"});
  n.disturbance_decay_s =
      r.number("controller.preview_nmpc.decay_s", 0.02, {0.0, 10.0, true, false});
  // [ms] the worker averages the reports over this window around each time it predicts at.
  s.scheme_params["smooth_ms"] =
      r.number("controller.preview_nmpc.smooth_ms", 0.0, Range::closed(0.0, 100.0));
  // [m/s] a previewed gust within this of still air is taken as still air (GustPreview).
  s.scheme_params["deadband_mps"] =
      r.number("controller.preview_nmpc.deadband_mps", 0.0, Range::closed(0.0, 50.0));
}

// sensors.gust_preview (scenario.hpp GustPreviewConfig); lead_ms or distance_m, not both.
void read_gust_preview(ConfigReader& r, Scenario& s) {
  GustPreviewConfig& g = s.sensors.gust_preview;
  const std::string k = "sensors.gust_preview";
  g.on = r.has(k);
  if (!g.on) {
    if (s.controller.scheme == "preview_nmpc") {
      r.fail(k,
             "a section (lead_ms or distance_m, noise_fraction, ...): scheme preview_nmpc "
             "predicts with the gust sensor it describes");
    }
    return;
  }
  if (s.controller.scheme != "preview_nmpc") {
    r.fail(k, "no section: only scheme preview_nmpc uses a gust preview");
  }
  const bool lead = r.has(k + ".lead_ms"), dist = r.has(k + ".distance_m");
  if (lead == dist) r.fail(k, "exactly one of lead_ms and distance_m");
  if (lead) g.lead_ms = r.number(k + ".lead_ms", std::nullopt, Range::closed(0.0, 1000.0));
  if (dist) {
    g.distance_m = r.number(k + ".distance_m", std::nullopt, Range::closed(0.0, 100.0));
  }
  g.noise_fraction = r.number(k + ".noise_fraction", 0.0, Range::closed(0.0, 1.0));
  g.bandwidth_hz = r.number(k + ".bandwidth_hz", 0.0, Range::closed(0.0, 1.0e4));
  g.rate_hz = r.number(k + ".rate_hz", 1000.0, {0.0, 1000.0, true, false});
  const double period = 1000.0 / g.rate_hz;  // [1 kHz samples]
  if (std::fabs(period - std::round(period)) > 1e-9) {
    r.fail(k + ".rate_hz", "a divisor of 1000 (the sensor reports on 1 kHz plant samples)");
  }
  g.seed = static_cast<unsigned long>(r.integer(k + ".seed", 1, Range::closed(0.0, 4294967295.0)));
  g.stale_ms = r.number(k + ".stale_ms", std::max(5.0, period), Range::closed(0.0, 1000.0));
  if (g.stale_ms < period) {
    r.fail(k + ".stale_ms", "at least the report period 1000 / rate_hz ms");
  }
  g.outage_start_s = r.number(k + ".outage_start_s", 0.0, Range::closed(0.0, 3600.0));
  g.outage_s = r.number(k + ".outage_s", 0.0, Range::closed(0.0, 3600.0));
}

const std::vector<SchemeEntry>& scheme_table() {
  static const std::vector<SchemeEntry> t = {{"open_loop", no_keys},
                                             {"nmpc", no_keys},
                                             {"robust_nmpc", no_keys},
                                             {"indi_robust_nmpc", no_keys},
                                             {"disturbance_aware_nmpc", disturbance_aware_keys},
                                             {"preview_nmpc", preview_keys},
                                             {"pitch_damper", pitch_damper_keys}};
  return t;
}

// A parameter_overrides map: each scalar parameter by name (its range is checked by
// model::apply_overrides), k_a as its list of five coefficients.
std::map<std::string, double> read_overrides(ConfigReader& r, const std::string& key) {
  std::map<std::string, double> o;
  for (const std::string& k : r.keys(key)) {
    if (k == "k_a") {
      const std::vector<double> ka = r.numbers(key + ".k_a", std::nullopt, 5);
      for (int i = 0; i < 5; ++i) o[model::ka_key(i)] = ka[static_cast<size_t>(i)];
    } else {
      o[k] = r.number(key + "." + k, std::nullopt);
    }
  }
  return o;
}

}  // namespace

const std::vector<std::string>& known_schemes() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v;
    for (const SchemeEntry& e : scheme_table()) v.push_back(e.name);
    return v;
  }();
  return s;
}

std::string scenarios_dir() { return config::data_dir("scenarios", "GUSTGUARD_SCENARIOS_DIR"); }

long Scenario::samples() const { return std::lround(duration_s / dt_s); }

Scenario load_scenario(const std::string& path) {
  ConfigReader r(path);
  Scenario s;
  s.file = std::filesystem::absolute(path).string();
  s.name = r.string("name", std::filesystem::path(path).stem().string());
  r.string("description", std::string());
  // A distributed realtime run may last a test campaign, or until it is stopped (the plant ends
  // it at the next tick on SIGINT/SIGTERM); the in-process runner holds a run in memory and
  // takes at most kMaxInProcessDurationS (sim::run).
  const std::string until = r.number_or_word("duration_s", std::nullopt, &s.duration_s,
                                             {"until_stopped"}, {0.0, kMaxDurationS, true, false});
  s.open_ended = until == "until_stopped";
  if (s.open_ended) s.duration_s = kMaxDurationS;

  s.gust.amplitude_mps = r.number("gust.amplitude_mps", 0.0, Range::closed(0.0, 50.0));
  s.gust.frequency_hz = r.number("gust.frequency_hz", 2.0, {0.0, 100.0, true, false});
  s.gust.start_s = r.number("gust.start_s", 0.0, Range::closed(0.0, kMaxDurationS));
  s.gust.repeat_s = r.number("gust.repeat_s", 0.0, Range::closed(0.0, kMaxDurationS));
  if (s.gust.repeat_s > 0.0 && s.gust.repeat_s < 1.0 / s.gust.frequency_hz) {
    char length[32];
    std::snprintf(length, sizeof length, "%g", 1.0 / s.gust.frequency_hz);
    r.fail("gust.repeat_s", std::string("expected 0 (one gust) or at least the gust's length ") +
                                length + " s (1 / gust.frequency_hz): gusts do not overlap");
  }
  s.gust.repeat_count = r.integer("gust.repeat_count", 0, Range::closed(0, 1.0e9));
  if (s.gust.repeat_count > 0 && s.gust.repeat_s == 0.0)
    r.fail("gust.repeat_count", "expected gust.repeat_s > 0 with it (the gusts' period)");
  s.summary_window_s = r.number("summary.window_s", 0.0, Range::closed(0.0, kMaxDurationS));

  s.parameters = r.string("parameters", std::string("paper"));
  s.parameter_overrides = read_overrides(r, "parameter_overrides");
  s.plant_parameter_overrides = read_overrides(r, "plant.parameter_overrides");
  const std::vector<double> x0 =
      r.numbers("initial_state", std::vector<double>(model::kNx, 0.0), model::kNx);
  for (int i = 0; i < model::kNx; ++i) s.initial_state[i] = x0[i];
  // [m, rad, m/s, rad/s, rad]: a wing section that starts inside what it could be in.
  static constexpr std::array<double, model::kNx> kInitialLimit = {1.0, 1.0, 10.0, 100.0, 1.0};
  static constexpr std::array<const char*, model::kNx> kInitialName = {"h", "alpha", "hdot",
                                                                       "alphadot", "beta"};
  for (int i = 0; i < model::kNx; ++i) {
    if (std::fabs(s.initial_state[i]) > kInitialLimit[i]) {
      char limit[32];
      std::snprintf(limit, sizeof limit, "%g", kInitialLimit[i]);
      r.fail("initial_state", "expected |" + std::string(kInitialName[i]) + "| (entry " +
                                  std::to_string(i + 1) + ") <= " + limit);
    }
  }

  ControllerConfig& c = s.controller;
  c.scheme = r.string("controller.scheme", std::string("open_loop"), known_schemes());
  for (const SchemeEntry& e : scheme_table()) {
    if (c.scheme == e.name) e.read_keys(r, s);
  }
  c.nmpc_period_ticks =
      static_cast<int>(r.integer("controller.nmpc_period_ticks", 1, Range::closed(1, 100)));
  const std::string w =
      r.number_or_word("controller.wbar", 0.0, &c.wbar, {"online"}, Range::closed(0.0, 1.0e6));
  c.wbar_online = (w == "online");
  NmpcConfig& n = c.nmpc;
  // The plan sample holds at most nmpc::kMaxHorizon steps (idl/gustguard_topics.idl).
  n.horizon_steps = static_cast<int>(
      r.integer("controller.horizon_steps", n.horizon_steps, Range::closed(1, nmpc::kMaxHorizon)));
  n.rk4_substeps =
      static_cast<int>(r.integer("controller.rk4_substeps", n.rk4_substeps, Range::closed(1, 100)));
  n.Q_u = r.number("controller.Q_u", n.Q_u, Range::closed(0.0, 1.0e6));
  n.slack_l1 = r.number("controller.slack_l1", n.slack_l1, Range::closed(0.0, 1.0e9));
  n.slack_l2 = r.number("controller.slack_l2", n.slack_l2, Range::closed(0.0, 1.0e9));
  n.max_iterations = static_cast<int>(
      r.integer("controller.max_iterations", n.max_iterations, Range::closed(1, 10000)));
  n.tolerance = r.number("controller.tolerance", n.tolerance, {0.0, 1.0, true, false});
  n.hessian_exact =
      r.string("controller.hessian", std::string("exact"), {"exact", "quasi_newton"}) == "exact";
  n.single_shooting = r.string("controller.formulation", std::string("single_shooting"),
                               {"multiple_shooting", "single_shooting"}) == "single_shooting";
  ModelCorrectionConfig& mc = c.model_correction;
  mc.law = r.string("controller.model_correction.law", mc.law, {"none", "rls"});
  mc.memory_s =
      r.number("controller.model_correction.memory_s", mc.memory_s, {0.0, 1000.0, true, false});
  if (mc.on() && c.scheme != "indi_robust_nmpc" && c.scheme != "disturbance_aware_nmpc" &&
      c.scheme != "preview_nmpc") {
    r.fail("controller.model_correction.law",
           "'rls' needs scheme indi_robust_nmpc or disturbance_aware_nmpc (the estimate comes "
           "from INDI)");
  }
  if (mc.on() && c.nmpc_period_ticks != 1) {
    r.fail("controller.model_correction.law",
           "expected controller.nmpc_period_ticks 1: INDI and the worker update the estimate on "
           "the same ticks");
  }
  TighteningConfig& t = c.tightening;
  t.lipschitz = r.number("controller.lipschitz", t.lipschitz, {0.0, 1.0e4, true, false});
  t.limit_deg = r.number("controller.limit_deg", t.limit_deg, {0.0, 90.0, true, false});
  t.margin_deg = r.number("controller.margin_deg", t.margin_deg, Range::closed(0.0, 90.0));
  if (t.margin_deg > t.limit_deg)
    r.fail("controller.margin_deg", "expected <= controller.limit_deg");
  if (!c.wbar_online && c.wbar > 0.0 && c.scheme == "nmpc") {
    r.fail("controller.wbar", "nominal nmpc uses no bound: expected 0 or use robust_nmpc");
  }
  if (c.wbar_online && c.scheme != "indi_robust_nmpc" && c.scheme != "disturbance_aware_nmpc" &&
      c.scheme != "preview_nmpc") {
    r.fail("controller.wbar",
           "'online' needs scheme indi_robust_nmpc or disturbance_aware_nmpc (the residue comes "
           "from INDI)");
  }

  s.indi.filter_order = static_cast<int>(r.integer("indi.filter_order", 2, Range::closed(1, 2)));
  s.indi.filter_cutoff_hz =
      r.number("indi.filter_cutoff_hz", s.indi.filter_cutoff_hz, {0.0, 500.0, true, true});
  s.indi.filter_damping =
      r.number("indi.filter_damping", s.indi.filter_damping, {0.0, 10.0, true, false});
  s.indi.k_u = r.number("indi.k_u", s.indi.k_u, {0.0, 100.0, true, false});

  s.degraded.law = r.string("degraded.law", s.degraded.law, {"lqr", "zero_plan"});
  s.degraded.input_weight_scale = r.number("degraded.input_weight_scale",
                                           s.degraded.input_weight_scale, {0.0, 1.0e6, true, true});

  s.bound.window_s = r.number("bound.window_s", s.bound.window_s, {0.0, 10.0, true, false});
  s.bound.initial_wbar =
      r.number("bound.initial_wbar", s.bound.initial_wbar, Range::closed(0.0, 1.0e6));

  const std::vector<double> ns =
      r.numbers("sensors.noise_std", std::vector<double>(model::kNx, 0.0), model::kNx,
                Range::closed(0.0, 10.0));
  for (int i = 0; i < model::kNx; ++i) s.sensors.noise_std[i] = ns[i];
  s.sensors.delay_ms = r.number("sensors.delay_ms", 0.0, Range::closed(0.0, 1000.0));
  if (s.sensors.delay_ms != std::floor(s.sensors.delay_ms)) {
    r.fail("sensors.delay_ms", "expected a whole number of milliseconds (1 kHz samples)");
  }
  s.sensors.seed =
      static_cast<unsigned long>(r.integer("sensors.seed", 1, Range::closed(0.0, 4294967295.0)));
  read_gust_preview(r, s);

  RealtimeConfig& rt = s.realtime;
  rt.plan_deadline_periods = r.number("realtime.plan_deadline_periods", rt.plan_deadline_periods,
                                      {1.0, 100.0, true, false});
  // A second without a fresh command or plan is a lost controller, not a late one: beyond it
  // the stale-command rule and the plan fallback would never act.
  rt.command_hold_ms =
      r.number("realtime.command_hold_ms", rt.command_hold_ms, {0.0, 1000.0, true, false});
  rt.plan_max_age_ms =
      r.number("realtime.plan_max_age_ms", rt.plan_max_age_ms, {0.0, 1000.0, true, false});
  rt.solve_budget_ms =
      r.number("realtime.solve_budget_ms", rt.solve_budget_ms, Range::closed(0.0, 1000.0));
  rt.plan_publish_phase_ms = r.number("realtime.plan_publish_phase_ms", rt.plan_publish_phase_ms,
                                      Range::closed(0.0, 1000.0));
  rt.latency_compensation = r.boolean("realtime.latency_compensation", rt.latency_compensation);

  s.security.dds = r.boolean("security.dds", false);

  r.finish();
  resolve_parameters(s);
  return s;
}

void resolve_parameters(Scenario& s) {
  // The parameter set: errors there name the parameter file; overrides name the scenario.
  s.params =
      model::load_params(s.parameters.find('/') != std::string::npos &&
                                 !std::filesystem::path(s.parameters).is_absolute()
                             ? (std::filesystem::path(s.file).parent_path() / s.parameters).string()
                             : s.parameters);
  model::apply_overrides(s.params, s.parameter_overrides, s.file, "parameter_overrides");
  (void)s.plant_params();
}

model::GustSensorConfig gust_sensor_config(const Scenario& s) {
  const GustPreviewConfig& g = s.sensors.gust_preview;
  model::GustSensorConfig c;
  // tau = d / U at the controllers' airspeed when the distance is given.
  c.lead_s = g.distance_m > 0.0 ? g.distance_m / s.params.U : 1e-3 * g.lead_ms;
  c.bandwidth_hz = g.bandwidth_hz;
  c.noise_std_mps = g.noise_fraction * s.gust.amplitude_mps;
  c.period_samples = static_cast<int>(std::lround(1000.0 / g.rate_hz));
  c.seed = g.seed;
  c.outage_start_s = g.outage_start_s;
  c.outage_s = g.outage_s;
  return c;
}

model::Params Scenario::plant_params() const {
  model::Params p = params;
  model::apply_overrides(p, plant_parameter_overrides, file, "plant.parameter_overrides");
  return p;
}

nlohmann::json overrides_json(const std::map<std::string, double>& o) {
  nlohmann::json j = nlohmann::json::object();
  std::vector<double> ka;
  for (int i = 0; i < 5; ++i) {
    const auto it = o.find(model::ka_key(i));
    if (it != o.end()) ka.push_back(it->second);
  }
  for (const auto& [k, v] : o) {
    if (k.rfind("k_a.", 0) != 0) j[k] = v;
  }
  if (ka.size() == 5) j["k_a"] = ka;
  return j;
}

nlohmann::json to_json(const model::Params& p) {
  return {{"name", p.name},
          {"source_file", p.source_file},
          {"gust_coupling", model::to_string(p.gust_coupling)},
          {"U", p.U},
          {"rho", p.rho},
          {"b", p.b},
          {"s", p.s},
          {"a_e", p.a_e},
          {"m_t", p.m_t},
          {"m_w", p.m_w},
          {"x_cg", p.x_cg},
          {"I_cg", p.I_cg},
          {"x_a", p.x_a()},
          {"I_a", p.I_a()},
          {"c_h", p.c_h},
          {"c_a", p.c_a},
          {"k_h0", p.k_h0},
          {"k_h2", p.k_h2},
          {"k_a", p.k_a},
          {"c_la", p.c_la},
          {"c_lb", p.c_lb},
          {"c_mb", p.c_mb},
          {"w_c", p.w_c},
          {"beta_max", p.beta_max}};
}

nlohmann::json to_json(const Scenario& s) {
  const ControllerConfig& c = s.controller;
  nlohmann::json controller = {
      {"scheme", c.scheme},
      {"nmpc_period_ticks", c.nmpc_period_ticks},
      {"horizon_steps", c.nmpc.horizon_steps},
      {"rk4_substeps", c.nmpc.rk4_substeps},
      {"Q_u", c.nmpc.Q_u},
      {"slack_l1", c.nmpc.slack_l1},
      {"slack_l2", c.nmpc.slack_l2},
      {"max_iterations", c.nmpc.max_iterations},
      {"tolerance", c.nmpc.tolerance},
      {"hessian", c.nmpc.hessian_exact ? "exact" : "quasi_newton"},
      {"formulation", c.nmpc.single_shooting ? "single_shooting" : "multiple_shooting"},
      {"lipschitz", c.tightening.lipschitz},
      {"limit_deg", c.tightening.limit_deg},
      {"margin_deg", c.tightening.margin_deg},
      {"model_correction",
       {{"law", c.model_correction.law}, {"memory_s", c.model_correction.memory_s}}}};
  if (c.wbar_online) {
    controller["wbar"] = "online";
  } else {
    controller["wbar"] = c.wbar;
  }
  std::vector<double> x0(s.initial_state.data(), s.initial_state.data() + model::kNx);
  for (const auto& [k, v] : s.scheme_params) controller[c.scheme][k] = v;
  if (c.nmpc.disturbance_law != "none") {
    controller[c.scheme]["law"] = c.nmpc.disturbance_law;
    controller[c.scheme]["decay_s"] = c.nmpc.disturbance_decay_s;
  }
  nlohmann::json sensors = {{"noise_std", s.sensors.noise_std},
                            {"delay_ms", s.sensors.delay_ms},
                            {"seed", s.sensors.seed}};
  if (const GustPreviewConfig& g = s.sensors.gust_preview; g.on) {
    nlohmann::json& j = sensors["gust_preview"];
    if (g.distance_m > 0.0) {
      j["distance_m"] = g.distance_m;
    } else {
      j["lead_ms"] = g.lead_ms;
    }
    j["noise_fraction"] = g.noise_fraction;
    j["bandwidth_hz"] = g.bandwidth_hz;
    j["rate_hz"] = g.rate_hz;
    j["seed"] = g.seed;
    j["stale_ms"] = g.stale_ms;
    j["outage_start_s"] = g.outage_start_s;
    j["outage_s"] = g.outage_s;
  }
  return {{"name", s.name},
          {"file", s.file},
          {"duration_s", s.duration_s},
          {"until_stopped", s.open_ended},
          {"dt_s", s.dt_s},
          {"gust",
           {{"amplitude_mps", s.gust.amplitude_mps},
            {"frequency_hz", s.gust.frequency_hz},
            {"start_s", s.gust.start_s},
            {"repeat_s", s.gust.repeat_s},
            {"repeat_count", s.gust.repeat_count}}},
          {"summary", {{"window_s", s.summary_window_s}}},
          {"parameters", s.parameters},
          {"parameter_overrides", overrides_json(s.parameter_overrides)},
          {"plant", {{"parameter_overrides", overrides_json(s.plant_parameter_overrides)}}},
          {"initial_state", x0},
          {"controller", controller},
          {"indi",
           {{"filter_order", s.indi.filter_order},
            {"filter_cutoff_hz", s.indi.filter_cutoff_hz},
            {"filter_damping", s.indi.filter_damping},
            {"k_u", s.indi.k_u}}},
          {"degraded",
           {{"law", s.degraded.law}, {"input_weight_scale", s.degraded.input_weight_scale}}},
          {"bound", {{"window_s", s.bound.window_s}, {"initial_wbar", s.bound.initial_wbar}}},
          {"sensors", sensors},
          {"realtime",
           {{"plan_deadline_periods", s.realtime.plan_deadline_periods},
            {"command_hold_ms", s.realtime.command_hold_ms},
            {"plan_max_age_ms", s.realtime.plan_max_age_ms},
            {"solve_budget_ms", s.realtime.solve_budget_ms},
            {"plan_publish_phase_ms", s.realtime.plan_publish_phase_ms},
            {"latency_compensation", s.realtime.latency_compensation}}},
          {"security", {{"dds", s.security.dds}}}};
}

}  // namespace gustguard::scenario
