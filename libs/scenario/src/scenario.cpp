#include "gustguard/scenario/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/keys.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "key_table.hpp"

namespace gustguard::scenario {

using config::ConfigError;
using config::ConfigReader;

const std::vector<std::string>& known_schemes() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v;
    for (const SchemeInfo& e : schemes()) v.push_back(e.name);
    return v;
  }();
  return s;
}

std::string scenarios_dir() { return config::data_dir("scenarios", "GUSTGUARD_SCENARIOS_DIR"); }

long Scenario::samples() const { return std::lround(duration_s / dt_s); }

// Every key through its entry of the key table (keys.cpp), in the table's order, each followed
// by the rules that name it; then the keys nobody declared are refused.
Scenario load_scenario(const std::string& path) {
  ConfigReader r(path);
  Scenario s;
  s.file = std::filesystem::absolute(path).string();
  for (const detail::Key& k : detail::keys()) {
    if (k.applies && !k.applies(s)) continue;
    k.read(r, s);
    for (const detail::Rule& rule : detail::rules()) {
      if (rule.key == k.name) rule.check(r, s);
    }
  }
  r.finish();
  // A key read here must have its entry (docs/scenario.md lists the entries): a read that goes
  // around the table is this code's error, not the file's.
  require_declared(r.consumed());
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

// The keys as loaded, through the key table (a key that does not apply is left out), and what
// the run derived from them.
nlohmann::json to_json(const Scenario& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const detail::Key& k : detail::keys()) {
    if (!k.dump || (k.applies && !k.applies(s))) continue;
    const nlohmann::json v = k.dump(s);
    if (v.is_null()) continue;
    std::string pointer = "/" + k.name;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    j[nlohmann::json::json_pointer(pointer)] = v;
  }
  j["file"] = s.file;
  j["until_stopped"] = s.open_ended;
  j["dt_s"] = s.dt_s;
  return j;
}

}  // namespace gustguard::scenario
