#pragma once
// A run's description, loaded from a scenario YAML file (deploy/scenarios/) and validated before
// anything runs. The defaults filled in here are what manifest.json records; each key's entry
// in the key table (libs/scenario/src/keys.cpp, docs/scenario.md) binds it to its member here.
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"

namespace gustguard::scenario {

struct NmpcConfig {
  int horizon_steps = 15;     // N
  double step_s = 0.01;       // T / N [s]
  int rk4_substeps = 5;       // RK4 steps per shooting interval (docs/nmpc.md)
  double Q_u = 0.01;          // input weight on the scaled input (the paper leaves it blank)
  double slack_l1 = 1.0e3;    // exact-penalty weight, linear, per rad of slack (scaled cost units)
  double slack_l2 = 1.0e4;    // quadratic penalty weight per rad^2
  int max_iterations = 50;    // Ipopt max_iter
  double tolerance = 1.0e-6;  // Ipopt tol
  bool hessian_exact = true;  // false: limited-memory quasi-Newton
  bool single_shooting = true;  // controller.formulation: single_shooting (condensed, inputs
                                // only) or multiple_shooting (docs/nmpc.md "Formulations")
  // What the prediction carries of INDI's disturbance estimate (disturbance_aware_nmpc only;
  // nmpc/disturbance.hpp): none, hold (held over the horizon), decay (w exp(-tau / decay_s)) or
  // gust_preview (the scenario's true gust over the horizon: a study's reference only).
  std::string disturbance_law = "none";
  double disturbance_decay_s = 0.05;  // [s]
};

struct TighteningConfig {
  double lipschitz = 15.0;  // l [1/s]
  double limit_deg = 20.0;  // nominal pitch constraint [deg]
  double margin_deg = 5.0;  // the tightened bound is never tighter than this [deg]
};

// The online model correction (docs/indi.md, "Model correction"): INDI and the worker estimate
// the plant's pitch-spring and flap-effectiveness errors from INDI's disturbance estimate, and
// INDI's law and the NMPC's prediction use the corrected model.
struct ModelCorrectionConfig {
  std::string law = "none";  // none | rls
  double memory_s = 1.0;     // [s] forgetting time constant
  bool on() const { return law != "none"; }
};

struct ControllerConfig {
  std::string scheme = "open_loop";  // a name of the scheme table (scenario/schemes.hpp)
  int nmpc_period_ticks = 1;         // 1: 100 Hz; 15: the paper's 6.67 Hz
  bool wbar_online = false;          // wbar: online
  double wbar = 0.0;                 // [rad/s^2] offline bound (0: nominal constraints)
  double control_period_s = 0.01;    // 100 Hz control tick
  NmpcConfig nmpc;
  TighteningConfig tightening;
  ModelCorrectionConfig model_correction;
};

struct IndiConfig {
  // Default filter: critically damped (no overshoot, so a step in the disturbance does not
  // inflate the online supremum), 50 Hz: the lowest cutoff at which eq. 23 with k_u = 4 keeps a
  // 25 % gain margin at 100 Hz (20 Hz, zeta 0.7071 is unstable there). docs/indi.md.
  int filter_order = 2;            // 1 or 2
  double filter_cutoff_hz = 50.0;  // [Hz] natural frequency of the sensor filter
  double filter_damping = 1.0;     // second-order filter damping ratio
  double k_u = 4.0;                // actuator tracking gain (eq. 23)
};

struct BoundConfig {
  double window_s = 0.15;     // t_s of eq. 16 [s]
  double initial_wbar = 0.0;  // [rad/s^2] online bound before the window has data
};

// The wing side's law for ticks without a usable plan (docs/indi.md, "Degraded mode").
struct DegradedConfig {
  std::string law = "lqr";           // lqr | zero_plan (INDI alone, or zero deflection)
  double input_weight_scale = 30.0;  // LQR: the NMPC's input weight Q_u times this (docs/indi.md)
};

// sensors.gust_preview: a gust sensor ahead of the wing (model::GustSensor; the scheme
// preview_nmpc predicts with it; gustguard-gustsensor over DDS).
struct GustPreviewConfig {
  bool on = false;              // the section is present
  double lead_ms = 0.0;         // [ms] tau = d / U (given, or from distance_m)
  double distance_m = 0.0;      // [m] d, when the scenario gives the distance (0: lead_ms given)
  double noise_fraction = 0.0;  // [-] noise std as a share of gust.amplitude_mps
  double bandwidth_hz = 0.0;    // [Hz] first-order lag; 0: none
  double rate_hz = 1000.0;      // [Hz] reports per second, a divisor of 1000
  unsigned long seed = 1;       // of the noise
  double stale_ms = 5.0;        // [ms] a newest report older than this at a solve: no preview
  double outage_start_s = 0.0;  // [s] the sensor reports nothing from here ...
  double outage_s = 0.0;        // [s] ... for this long (0: never)
};

struct SensorConfig {
  std::array<double, model::kNx> noise_std = {0, 0, 0, 0, 0};  // per state, SI units
  double delay_ms = 0.0;                                       // [ms] whole samples at 1 kHz
  unsigned long seed = 1;
  GustPreviewConfig gust_preview;
};

struct RealtimeConfig {
  double plan_deadline_periods = 1.5;  // plan deadline as a multiple of the plan period
  double command_hold_ms = 30.0;       // plant holds a stale command this long, then zeroes it
  double plan_max_age_ms = 150.0;      // indi shifts an old plan this long, then falls back
  // The worker's solve budget per 10 ms of plan period (x nmpc_period_ticks): a solve still
  // running after this long stops (status time_limit, unusable: indi shifts the previous plan)
  // and is published. 0: no limit.
  double solve_budget_ms = 8.0;
  // The worker publishes each plan this long after its state was published (at once if the
  // solve took longer): plans arrive at a steady spacing. Not scaled. 0: at once. 7 ms: a plan
  // is late (deadline 1.5 periods) only if it leaves more than 5 ms after the phase, 12 ms after
  // its state, beyond the 8 ms budget's longest solves (about 9.3 ms from the state).
  double plan_publish_phase_ms = 7.0;
  // indi applies a plan at its age in ticks and the worker solves from the state predicted over
  // the delay it observes (docs/latency.md); false: the newest plan is applied at the step the
  // schedule gives (as if it had come at once) and the worker solves from the measured state.
  bool latency_compensation = true;
};

// The distributed run's DDS layer (docs/security.md).
struct SecurityConfig {
  // Every participant must use DDS Security (authentication, access control, encryption):
  // launch.sh runs as with --secure, and a service whose profile lacks it refuses to start.
  bool dds = false;
};

// [s] the longest run a scenario may ask for (a week: a test campaign in realtime).
inline constexpr double kMaxDurationS = 7 * 86400.0;
// [s] the longest the in-process runner takes: it holds the whole trajectory in memory.
inline constexpr double kMaxInProcessDurationS = 3600.0;

struct Scenario {
  std::string name;
  std::string file;         // absolute path it was loaded from
  double duration_s = 5.0;  // [s] (kMaxDurationS for a run until_stopped)
  // duration_s: until_stopped, a realtime run that ends on SIGINT/SIGTERM (the plant ends it at
  // the next tick, and the record is closed as at a planned end).
  bool open_ended = false;
  // [s] summary.json's figures over consecutive windows of this length as well as the whole run
  // (sim::WindowMetrics); 0: the gust's period when it repeats, else 60 s.
  double summary_window_s = 0.0;
  double dt_s = 0.001;  // [s] plant step (1 kHz)
  model::Gust gust{4.0, 2.0, 0.0};
  std::string parameters = "paper";  // parameter set name or file
  // Overrides of the wing both the controllers' model and the plant have (k_a by model::ka_key).
  std::map<std::string, double> parameter_overrides;
  model::Params params;  // the controllers' model: the set with parameter_overrides applied
  // `plant.parameter_overrides`: the plant alone, on top of `params` (a wing that is not its
  // model). Empty: the plant is the model.
  std::map<std::string, double> plant_parameter_overrides;
  model::State initial_state = model::State::Zero();
  ControllerConfig controller;
  // Keys of schemes that carry their own parameters (controller.<scheme>.<key>), as read by
  // their entries in the key table (scenario/src/keys.cpp) with their defaults filled in.
  std::map<std::string, double> scheme_params;
  IndiConfig indi;
  DegradedConfig degraded;
  BoundConfig bound;
  SensorConfig sensors;
  RealtimeConfig realtime;
  SecurityConfig security;

  long samples() const;  // number of 1 kHz steps
  bool plant_differs() const { return !plant_parameter_overrides.empty(); }
  // What the plant integrates: params with plant_parameter_overrides applied (validated on load).
  model::Params plant_params() const;
  bool closed_loop() const;  // a controller acts (the scheme table: not open_loop's class)
  // The worker solves with indi's disturbance estimate of the tick (the estimate topic): the
  // scheme's property (scenario/schemes.hpp), or the model correction, whose estimate of the
  // plant's errors comes from it too.
  bool uses_estimate() const;
};

// The gust sensor sensors.gust_preview describes (its noise from the gust's amplitude).
model::GustSensorConfig gust_sensor_config(const Scenario& s);

// The schemes the runner knows (for validation of controller.scheme).
const std::vector<std::string>& known_schemes();

// Loads and validates; throws config::ConfigError (file, key, line, expected).
Scenario load_scenario(const std::string& path);

// Sets params from the set and parameter_overrides, and checks plant_parameter_overrides on top;
// a study that changes the overrides calls it again. Errors name `s.file` and the override's key.
void resolve_parameters(Scenario& s);

// The scenario as loaded, defaults filled in, as YAML-compatible JSON text (for manifests).
nlohmann::json to_json(const Scenario& s);
nlohmann::json to_json(const model::Params& p);

// Directory of the project's scenarios.
std::string scenarios_dir();

}  // namespace gustguard::scenario
