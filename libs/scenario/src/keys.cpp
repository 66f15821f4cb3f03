// The key table: every scenario key once, bound to its member of Scenario (whose initializer in
// scenario.hpp is the key's default unless the entry says otherwise), with its unit, its rule
// and its help; the rules across keys beside it. load_scenario reads only through it, to_json
// dumps through it and docs/scenario.md is printed from it (docs/extending.md).
#include "gustguard/scenario/keys.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "gustguard/model/horizon.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "key_table.hpp"

namespace gustguard::scenario::detail {

namespace {

using config::ConfigReader;
using config::Range;
using json = nlohmann::json;

// A member read and written through two lambdas (one path, said once).
#define GG_FIELD(path) \
  [](const Scenario& s) { return s.path; }, [](Scenario& s, const auto& v) { s.path = v; }

// What the struct's initializers give: the defaults of the keys that say no other.
const Scenario& defaults() {
  static const Scenario s;
  return s;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
std::string text_of(double v) { return num(v); }
std::string text_of(long v) { return std::to_string(v); }
std::string text_of(const std::string& v) { return v; }
std::string text_of(bool v) { return v ? "true" : "false"; }

// How an absent key is filled: the struct's initializer (the usual case), a value of the
// entry's own, a value computed from the keys read before it, or none.
template <class T>
struct Default {
  enum Kind { kStruct, kValue, kComputed, kRequired, kSkipped } kind = kStruct;
  T value{};
  std::function<T(const Scenario&)> computed;
  std::string text;  // for kComputed and kSkipped, and an explanation for kValue

  std::optional<T> at(const T& initializer, const Scenario& s) const {
    switch (kind) {
      case kStruct:
        return initializer;
      case kValue:
        return value;
      case kComputed:
        return computed(s);
      default:
        return std::nullopt;
    }
  }
  std::string doc(const T& initializer) const {
    switch (kind) {
      case kStruct:
        return text_of(initializer);
      case kValue:
        return text_of(value) + (text.empty() ? "" : " (" + text + ")");
      case kRequired:
        return "required";
      default:
        return text;
    }
  }
};
template <class T>
Default<T> value(T v, std::string why = "") {
  Default<T> d;
  d.kind = Default<T>::kValue;
  d.value = v;
  d.text = std::move(why);
  return d;
}
template <class T>
Default<T> computed(std::function<T(const Scenario&)> f, std::string text) {
  Default<T> d;
  d.kind = Default<T>::kComputed;
  d.computed = std::move(f);
  d.text = std::move(text);
  return d;
}
template <class T>
Default<T> required() {
  Default<T> d;
  d.kind = Default<T>::kRequired;
  return d;
}
// Read only when given (what it stands for comes from another key then).
template <class T>
Default<T> skipped(std::string text) {
  Default<T> d;
  d.kind = Default<T>::kSkipped;
  d.text = std::move(text);
  return d;
}

struct Gate {
  std::function<bool(const Scenario&)> applies;
  std::string when;
};
Gate with_scheme(const char* name) {
  return {[name](const Scenario& s) { return s.controller.scheme == name; },
          std::string("scheme ") + name};
}
const Gate& with_preview() {
  static const Gate g{[](const Scenario& s) { return s.sensors.gust_preview.on; },
                      "sensors.gust_preview given"};
  return g;
}

std::string range_text(const Range& r) {
  std::string d = r.describe();
  return d.rfind("in ", 0) == 0 ? d.substr(3) : d;
}
std::string words_text(const std::vector<std::string>& w) {
  std::string out;
  for (const std::string& x : w) out += (out.empty() ? "" : ", ") + x;
  return out;
}

Key base(std::string name, std::string type, std::string unit, std::string rule, std::string help,
         const Gate& gate) {
  Key k;
  k.name = std::move(name);
  k.type = std::move(type);
  k.unit = std::move(unit);
  k.rule = std::move(rule);
  k.help = std::move(help);
  k.applies = gate.applies;
  k.when = gate.when;
  return k;
}

template <class Get, class Set>
Key number(std::string name, std::string unit, Range range, Get get, Set set, std::string help,
           Default<double> def = {}, const Gate& gate = {}) {
  Key k = base(name, "number", std::move(unit), range_text(range), std::move(help), gate);
  const double init = get(defaults());
  k.default_text = def.doc(init);
  k.read = [name, range, set, def, init](ConfigReader& r, Scenario& s) {
    if (def.kind == Default<double>::kSkipped && !r.has(name)) return;
    set(s, r.number(name, def.at(init, s), range));
  };
  k.dump = [get](const Scenario& s) { return json(get(s)); };
  return k;
}

template <class Get, class Set>
Key integer(std::string name, std::string unit, Range range, Get get, Set set, std::string help,
            const Gate& gate = {}) {
  Key k = base(name, "whole number", std::move(unit), range_text(range), std::move(help), gate);
  const long init = static_cast<long>(get(defaults()));
  k.default_text = text_of(init);
  k.read = [name, range, set, init](ConfigReader& r, Scenario& s) {
    set(s, r.integer(name, init, range));
  };
  k.dump = [get](const Scenario& s) { return json(get(s)); };
  return k;
}

template <class Get, class Set>
Key word(std::string name, std::vector<std::string> words, Get get, Set set, std::string help,
         Default<std::string> def = {}, const Gate& gate = {}) {
  Key k = base(name, "word", "", "one of: " + words_text(words), std::move(help), gate);
  const std::string init = get(defaults());
  k.default_text = def.doc(init);
  k.read = [name, words, set, def, init](ConfigReader& r, Scenario& s) {
    set(s, r.string(name, def.at(init, s), words));
  };
  k.dump = [get](const Scenario& s) { return json(get(s)); };
  return k;
}

// A word that sets a flag: true for `yes`, false for the other.
template <class Get, class Set>
Key word_flag(std::string name, std::vector<std::string> words, std::string yes, Get get, Set set,
              std::string help) {
  Key k = base(name, "word", "", "one of: " + words_text(words), std::move(help), {});
  const std::string no = words[0] == yes ? words[1] : words[0];
  const std::string init = get(defaults()) ? yes : no;
  k.default_text = init;
  k.read = [name, words, yes, set, init](ConfigReader& r, Scenario& s) {
    set(s, r.string(name, init, words) == yes);
  };
  k.dump = [get, yes, no](const Scenario& s) { return json(get(s) ? yes : no); };
  return k;
}

template <class Get, class Set>
Key boolean(std::string name, Get get, Set set, std::string help) {
  Key k = base(name, "true or false", "", "", std::move(help), {});
  const bool init = get(defaults());
  k.default_text = text_of(init);
  k.read = [name, set, init](ConfigReader& r, Scenario& s) { set(s, r.boolean(name, init)); };
  k.dump = [get](const Scenario& s) { return json(get(s)); };
  return k;
}

// The five state entries [h, alpha, hdot, alphadot, beta] as a list (an Eigen vector or an
// array in Scenario).
#define GG_ENTRIES(path) \
  [](const Scenario& s) { return s.path; }, [](Scenario & s) -> auto& { return s.path; }
template <class Get, class Ref>
Key state_list(std::string name, std::string unit, Range range, Get get, Ref ref,
               std::string help) {
  Key k = base(name, "list of 5 numbers", std::move(unit), range_text(range), std::move(help), {});
  const auto list = [get](const Scenario& s) {
    const auto x = get(s);
    std::vector<double> v(model::kNx);
    for (int i = 0; i < model::kNx; ++i) v[static_cast<size_t>(i)] = x[i];
    return v;
  };
  const std::vector<double> init = list(defaults());
  std::string d;
  for (double v : init) d += (d.empty() ? "" : ", ") + num(v);
  k.default_text = "[" + d + "]";
  k.read = [name, range, ref, init](ConfigReader& r, Scenario& s) {
    const std::vector<double> v = r.numbers(name, init, model::kNx, range);
    auto& x = ref(s);
    for (int i = 0; i < model::kNx; ++i) x[i] = v[static_cast<size_t>(i)];
  };
  k.dump = [list](const Scenario& s) { return json(list(s)); };
  return k;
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
json overrides_json(const std::map<std::string, double>& o) {
  json j = json::object();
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
template <class Get, class Set>
Key overrides(std::string name, Get get, Set set, std::string help) {
  Key k = base(name, "map of parameter names to numbers", "", "names of deploy/params/paper.yaml",
               std::move(help), {});
  k.default_text = "{}";
  k.map = true;
  k.read = [name, set](ConfigReader& r, Scenario& s) { set(s, read_overrides(r, name)); };
  k.dump = [get](const Scenario& s) { return overrides_json(get(s)); };
  return k;
}

// A key of a scheme's own (controller.<scheme>.<key>) kept in Scenario::scheme_params.
Key scheme_number(const char* scheme, const char* key, std::string unit, Range range, double def,
                  std::string help) {
  const std::string name = std::string("controller.") + scheme + "." + key;
  Key k = base(name, "number", std::move(unit), range_text(range), std::move(help),
               with_scheme(scheme));
  k.default_text = num(def);
  k.read = [name, key, range, def](ConfigReader& r, Scenario& s) {
    s.scheme_params[key] = r.number(name, def, range);
  };
  k.dump = [key](const Scenario& s) {
    const auto it = s.scheme_params.find(key);
    return it == s.scheme_params.end() ? json() : json(it->second);
  };
  return k;
}

// [m, rad, m/s, rad/s, rad]: a wing section that starts inside what it could be in.
constexpr std::array<double, model::kNx> kInitialLimit = {1.0, 1.0, 10.0, 100.0, 1.0};
constexpr std::array<const char*, model::kNx> kStateName = {"h", "alpha", "hdot", "alphadot",
                                                            "beta"};

std::vector<Key> make_keys() {
  const Range kDuration{0.0, kMaxDurationS, true, false};
  const Range kSeed = Range::closed(0.0, 4294967295.0);
  std::vector<Key> t;

  // --- The run.
  {
    Key k = base("name", "text", "", "", "the run's name in manifests and reports", {});
    k.default_text = "the file's name without .yaml";
    k.read = [](ConfigReader& r, Scenario& s) {
      s.name = r.string("name", std::filesystem::path(r.file()).stem().string());
    };
    k.dump = [](const Scenario& s) { return json(s.name); };
    t.push_back(k);
  }
  {
    Key k =
        base("description", "text", "", "", "free text for the reader (not in the manifest)", {});
    k.default_text = "empty";
    k.read = [](ConfigReader& r, Scenario&) { r.string("description", std::string()); };
    t.push_back(k);
  }
  {
    // A distributed realtime run may last a test campaign, or until it is stopped (the plant ends
    // it at the next tick on SIGINT/SIGTERM); the in-process runner holds a run in memory and
    // takes at most kMaxInProcessDurationS (sim::run).
    Key k = base("duration_s", "number or word", "s", range_text(kDuration) + " or until_stopped",
                 "the run's length; until_stopped: a realtime run that ends on SIGINT/SIGTERM "
                 "(gustguard-sim takes at most " +
                     num(kMaxInProcessDurationS) + " s)",
                 {});
    k.default_text = "required";
    k.read = [kDuration](ConfigReader& r, Scenario& s) {
      const std::string w =
          r.number_or_word("duration_s", std::nullopt, &s.duration_s, {"until_stopped"}, kDuration);
      s.open_ended = w == "until_stopped";
      if (s.open_ended) s.duration_s = kMaxDurationS;
    };
    k.dump = [](const Scenario& s) { return json(s.duration_s); };
    t.push_back(k);
  }

  // --- The gust (model::Gust).
  t.push_back(number("gust.amplitude_mps", "m/s", Range::closed(0.0, 50.0),
                     GG_FIELD(gust.amplitude_mps), "G, the peak vertical gust velocity",
                     value(0.0, "no gust")));
  t.push_back(number("gust.frequency_hz", "Hz", {0.0, 100.0, true, false},
                     GG_FIELD(gust.frequency_hz), "f: the 1-cosine gust lasts 1 / f"));
  t.push_back(number("gust.start_s", "s", Range::closed(0.0, kMaxDurationS), GG_FIELD(gust.start_s),
                     "t0, when the (first) gust begins"));
  t.push_back(number("gust.repeat_s", "s", Range::closed(0.0, kMaxDurationS),
                     GG_FIELD(gust.repeat_s), "a new gust every repeat_s from t0; 0: one gust"));
  t.push_back(integer("gust.repeat_count", "", Range::closed(0, 1.0e9), GG_FIELD(gust.repeat_count),
                      "gusts in all when repeating; 0: no end (until the run ends)"));
  t.push_back(number("summary.window_s", "s", Range::closed(0.0, kMaxDurationS),
                     GG_FIELD(summary_window_s),
                     "summary.json's figures over consecutive windows of this length too; 0: the "
                     "gust's period when it repeats, else 60 s"));

  // --- The wing.
  t.push_back(word("parameters", {}, GG_FIELD(parameters),
                   "the parameter set: a name in deploy/params/ or a file (relative to the "
                   "scenario's directory when it has a /)"));
  t.back().type = "text";
  t.back().rule = "";
  t.push_back(overrides("parameter_overrides", GG_FIELD(parameter_overrides),
                        "parameters the controllers' model and the plant both change (k_a as its "
                        "list of five coefficients)"));
  t.push_back(overrides("plant.parameter_overrides", GG_FIELD(plant_parameter_overrides),
                        "parameters of the plant alone, on top of parameter_overrides (a wing "
                        "that is not its model)"));
  t.push_back(state_list("initial_state", "m, rad, m/s, rad/s, rad", {}, GG_ENTRIES(initial_state),
                         "[h, alpha, hdot, alphadot, beta] at t = 0"));

  // --- The controller.
  {
    std::vector<std::string> names;
    for (const SchemeInfo& e : schemes()) names.push_back(e.name);
    t.push_back(word("controller.scheme", names, GG_FIELD(controller.scheme),
                     "the control scheme (the table of schemes below)"));
  }
  // The schemes' own keys, read right after the scheme.
  t.push_back(scheme_number("pitch_damper", "k_alpha", "rad/rad", Range::closed(0.0, 100.0), 0.5,
                            "the pitch gain of beta_c = -(k_alpha alpha + k_alphadot alphadot)"));
  t.push_back(scheme_number("pitch_damper", "k_alphadot", "rad/(rad/s)", Range::closed(0.0, 100.0),
                            0.05, "the pitch-rate gain"));
  // disturbance_aware_nmpc: the NMPC predicts with INDI's estimate, extrapolated by a law
  // (docs/nmpc.md "Disturbance-aware prediction"); gust_preview: the scenario's true gust
  // instead, a study's reference that no controller can realise.
  t.push_back(word("controller.disturbance_aware_nmpc.law", {"hold", "decay", "gust_preview"},
                   GG_FIELD(controller.nmpc.disturbance_law),
                   "how the prediction carries INDI's estimate: held, decaying by decay_s, or "
                   "the true gust (a study's reference)",
                   value<std::string>("hold"), with_scheme("disturbance_aware_nmpc")));
  t.push_back(number("controller.disturbance_aware_nmpc.decay_s", "s", {0.0, 10.0, true, false},
                     GG_FIELD(controller.nmpc.disturbance_decay_s),
                     "the decay law's time constant: w exp(-tau / decay_s)", {},
                     with_scheme("disturbance_aware_nmpc")));
  // preview_nmpc: the gust sensor's preview where it reaches and INDI's estimate by the decay
  // law beyond it, or over the whole horizon when the preview is stale (docs/nmpc.md).
  t.push_back(word("controller.preview_nmpc.law", {"preview"},
                   GG_FIELD(controller.nmpc.disturbance_law),
                   "the scheme's one law (a manifest's scenario names it)",
                   value<std::string>("preview"), with_scheme("preview_nmpc")));
  t.push_back(number("controller.preview_nmpc.decay_s", "s", {0.0, 10.0, true, false},
                     GG_FIELD(controller.nmpc.disturbance_decay_s),
                     "the decay of INDI's estimate beyond the preview", value(0.02),
                     with_scheme("preview_nmpc")));
  t.push_back(scheme_number("preview_nmpc", "smooth_ms", "ms", Range::closed(0.0, 100.0), 0.0,
                            "the worker averages the reports over this window around each time "
                            "it predicts at"));
  t.push_back(scheme_number("preview_nmpc", "deadband_mps", "m/s", Range::closed(0.0, 50.0), 0.0,
                            "a previewed gust within this of still air is taken as still air"));

  t.push_back(integer("controller.nmpc_period_ticks", "ticks", Range::closed(1, 100),
                      GG_FIELD(controller.nmpc_period_ticks),
                      "a solve every this many 10 ms ticks (1: 100 Hz; 15: the paper's 6.67 Hz)"));
  {
    const Range kWbar = Range::closed(0.0, 1.0e6);
    Key k = base("controller.wbar", "number or word", "rad/s^2", range_text(kWbar) + " or online",
                 "the bound on the pitch disturbance the constraints are tightened by; online: "
                 "the bound service's sliding supremum of INDI's residue",
                 {});
    k.default_text = num(defaults().controller.wbar);
    k.read = [kWbar](ConfigReader& r, Scenario& s) {
      ControllerConfig& c = s.controller;
      c.wbar_online = r.number_or_word("controller.wbar", defaults().controller.wbar, &c.wbar,
                                       {"online"}, kWbar) == "online";
    };
    k.dump = [](const Scenario& s) {
      return s.controller.wbar_online ? json("online") : json(s.controller.wbar);
    };
    t.push_back(k);
  }
  t.push_back(integer("controller.horizon_steps", "steps", Range::closed(1, model::kMaxHorizon),
                      GG_FIELD(controller.nmpc.horizon_steps),
                      "N, the prediction horizon in 10 ms steps (the plan sample holds at most " +
                          std::to_string(model::kMaxHorizon) + ")"));
  t.push_back(integer("controller.rk4_substeps", "", Range::closed(1, 100),
                      GG_FIELD(controller.nmpc.rk4_substeps),
                      "RK4 steps per shooting interval (docs/nmpc.md)"));
  t.push_back(number("controller.Q_u", "", Range::closed(0.0, 1.0e6), GG_FIELD(controller.nmpc.Q_u),
                     "the input weight on the scaled input (the paper leaves it blank)"));
  t.push_back(number("controller.slack_l1", "per rad", Range::closed(0.0, 1.0e9),
                     GG_FIELD(controller.nmpc.slack_l1),
                     "the exact penalty's linear weight on the slack (scaled cost units)"));
  t.push_back(number("controller.slack_l2", "per rad^2", Range::closed(0.0, 1.0e9),
                     GG_FIELD(controller.nmpc.slack_l2), "the penalty's quadratic weight"));
  t.push_back(integer("controller.max_iterations", "", Range::closed(1, 10000),
                      GG_FIELD(controller.nmpc.max_iterations),
                      "Ipopt's max_iter: a solve stopped there is not usable"));
  t.push_back(number("controller.tolerance", "", {0.0, 1.0, true, false},
                     GG_FIELD(controller.nmpc.tolerance), "Ipopt's tol"));
  t.push_back(word_flag("controller.hessian", {"exact", "quasi_newton"}, "exact",
                        GG_FIELD(controller.nmpc.hessian_exact),
                        "the Lagrangian's Hessian: exact, or Ipopt's limited-memory quasi-Newton"));
  t.push_back(word_flag("controller.formulation", {"multiple_shooting", "single_shooting"},
                        "single_shooting", GG_FIELD(controller.nmpc.single_shooting),
                        "single_shooting (condensed, inputs only) or multiple_shooting "
                        "(docs/nmpc.md \"Formulations\")"));
  t.push_back(word("controller.model_correction.law", {"none", "rls"},
                   GG_FIELD(controller.model_correction.law),
                   "the online correction of the pitch spring and the flap effectiveness from "
                   "INDI's estimate (docs/indi.md \"Model correction\")"));
  t.push_back(number("controller.model_correction.memory_s", "s", {0.0, 1000.0, true, false},
                     GG_FIELD(controller.model_correction.memory_s),
                     "the correction's forgetting time constant"));
  t.push_back(number("controller.lipschitz", "1/s", {0.0, 1.0e4, true, false},
                     GG_FIELD(controller.tightening.lipschitz),
                     "l, the Lipschitz constant of the tightening"));
  t.push_back(number("controller.limit_deg", "deg", {0.0, 90.0, true, false},
                     GG_FIELD(controller.tightening.limit_deg), "the nominal pitch constraint"));
  t.push_back(number("controller.margin_deg", "deg", Range::closed(0.0, 90.0),
                     GG_FIELD(controller.tightening.margin_deg),
                     "the tightened bound is never tighter than this"));

  // --- INDI and its fallback (docs/indi.md).
  t.push_back(integer("indi.filter_order", "", Range::closed(1, 2), GG_FIELD(indi.filter_order),
                      "the sensor filter's order"));
  t.push_back(number("indi.filter_cutoff_hz", "Hz", {0.0, 500.0, true, true},
                     GG_FIELD(indi.filter_cutoff_hz), "the sensor filter's natural frequency"));
  t.push_back(number("indi.filter_damping", "", {0.0, 10.0, true, false},
                     GG_FIELD(indi.filter_damping), "the second-order filter's damping ratio"));
  t.push_back(number("indi.k_u", "1/s", {0.0, 100.0, true, false}, GG_FIELD(indi.k_u),
                     "the actuator tracking gain (eq. 23)"));
  t.push_back(word("degraded.law", {"lqr", "zero_plan"}, GG_FIELD(degraded.law),
                   "the wing side's law for ticks without a usable plan (docs/indi.md "
                   "\"Degraded mode\")"));
  t.push_back(number("degraded.input_weight_scale", "", {0.0, 1.0e6, true, true},
                     GG_FIELD(degraded.input_weight_scale),
                     "the LQR's input weight: controller.Q_u times this"));
  t.push_back(number("bound.window_s", "s", {0.0, 10.0, true, false}, GG_FIELD(bound.window_s),
                     "t_s of eq. 16, the online bound's sliding window"));
  t.push_back(number("bound.initial_wbar", "rad/s^2", Range::closed(0.0, 1.0e6),
                     GG_FIELD(bound.initial_wbar), "the online bound before its window has data"));

  // --- The sensors.
  t.push_back(state_list("sensors.noise_std", "m, rad, m/s, rad/s, rad", Range::closed(0.0, 10.0),
                         GG_ENTRIES(sensors.noise_std),
                         "the measurement noise's standard deviation per state entry"));
  t.push_back(number("sensors.delay_ms", "ms", Range::closed(0.0, 1000.0),
                     GG_FIELD(sensors.delay_ms), "the measurement delay"));
  t.push_back(integer("sensors.seed", "", kSeed, GG_FIELD(sensors.seed), "of the noise"));
  t.back().rule = "[0, 4294967295]";
  {
    // sensors.gust_preview: a gust sensor ahead of the wing (model::GustSensor).
    Key k = base("sensors.gust_preview", "section", "", "", "a gust sensor ahead of the wing", {});
    k.default_text = "absent";
    k.read = [](ConfigReader& r, Scenario& s) {
      s.sensors.gust_preview.on = r.has("sensors.gust_preview");
    };
    t.push_back(k);
  }
  const Gate& p = with_preview();
  t.push_back(number("sensors.gust_preview.lead_ms", "ms", Range::closed(0.0, 1000.0),
                     GG_FIELD(sensors.gust_preview.lead_ms),
                     "tau, how far ahead of the wing the sensor sees the gust",
                     skipped<double>("none (or distance_m)"), p));
  t.back().dump = [](const Scenario& s) {
    const GustPreviewConfig& g = s.sensors.gust_preview;
    return g.distance_m > 0.0 ? json() : json(g.lead_ms);
  };
  t.push_back(number("sensors.gust_preview.distance_m", "m", Range::closed(0.0, 100.0),
                     GG_FIELD(sensors.gust_preview.distance_m),
                     "d, the sensor's distance ahead of the wing: tau = d / U",
                     skipped<double>("none (or lead_ms)"), p));
  t.back().dump = [](const Scenario& s) {
    const GustPreviewConfig& g = s.sensors.gust_preview;
    return g.distance_m > 0.0 ? json(g.distance_m) : json();
  };
  t.push_back(number("sensors.gust_preview.noise_fraction", "", Range::closed(0.0, 1.0),
                     GG_FIELD(sensors.gust_preview.noise_fraction),
                     "the reports' noise std as a share of gust.amplitude_mps", {}, p));
  t.push_back(number("sensors.gust_preview.bandwidth_hz", "Hz", Range::closed(0.0, 1.0e4),
                     GG_FIELD(sensors.gust_preview.bandwidth_hz),
                     "the sensor's first-order lag; 0: none", {}, p));
  t.push_back(number("sensors.gust_preview.rate_hz", "Hz", {0.0, 1000.0, true, false},
                     GG_FIELD(sensors.gust_preview.rate_hz), "reports per second", {}, p));
  t.push_back(integer("sensors.gust_preview.seed", "", kSeed, GG_FIELD(sensors.gust_preview.seed),
                      "of the reports' noise", p));
  t.back().rule = "[0, 4294967295]";
  t.push_back(number(
      "sensors.gust_preview.stale_ms", "ms", Range::closed(0.0, 1000.0),
      GG_FIELD(sensors.gust_preview.stale_ms),
      "a newest report older than this at a solve: no preview",
      computed<double>(
          [](const Scenario& s) { return std::max(5.0, 1000.0 / s.sensors.gust_preview.rate_hz); },
          "the larger of 5 and 1000 / rate_hz"),
      p));
  t.push_back(number("sensors.gust_preview.outage_start_s", "s", Range::closed(0.0, 3600.0),
                     GG_FIELD(sensors.gust_preview.outage_start_s),
                     "the sensor reports nothing from here ...", {}, p));
  t.push_back(number("sensors.gust_preview.outage_s", "s", Range::closed(0.0, 3600.0),
                     GG_FIELD(sensors.gust_preview.outage_s), "... for this long (0: never)", {},
                     p));

  // --- The distributed run (docs/architecture.md, docs/latency.md, docs/security.md).
  t.push_back(number("realtime.plan_deadline_periods", "plan periods", {1.0, 100.0, true, false},
                     GG_FIELD(realtime.plan_deadline_periods),
                     "a plan later than this is counted late"));
  // A second without a fresh command or plan is a lost controller, not a late one: beyond it
  // the stale-command rule and the plan fallback would never act.
  t.push_back(number("realtime.command_hold_ms", "ms", {0.0, 1000.0, true, false},
                     GG_FIELD(realtime.command_hold_ms),
                     "the plant holds a stale command this long, then zeroes it"));
  t.push_back(number("realtime.plan_max_age_ms", "ms", {0.0, 1000.0, true, false},
                     GG_FIELD(realtime.plan_max_age_ms),
                     "indi shifts an old plan this long, then falls back to degraded.law"));
  t.push_back(number("realtime.solve_budget_ms", "ms", Range::closed(0.0, 1000.0),
                     GG_FIELD(realtime.solve_budget_ms),
                     "the solve budget per 10 ms of plan period: a longer solve stops "
                     "(time_limit, unusable); 0: no limit"));
  t.push_back(number("realtime.plan_publish_phase_ms", "ms", Range::closed(0.0, 1000.0),
                     GG_FIELD(realtime.plan_publish_phase_ms),
                     "the worker publishes each plan this long after its state was published "
                     "(at once if the solve took longer); 0: at once"));
  t.push_back(boolean("realtime.latency_compensation", GG_FIELD(realtime.latency_compensation),
                      "indi applies a plan at its age and the worker solves from the state "
                      "predicted over the delay it observes (docs/latency.md)"));
  t.push_back(boolean("security.dds", GG_FIELD(security.dds),
                      "every participant must use DDS Security: launch.sh runs as with --secure "
                      "(docs/security.md)"));
  return t;
}

std::string limit_text(double v) { return num(v); }
std::string initial_limits_text() {
  static constexpr std::array<const char*, model::kNx> kUnit = {"m", "rad", "m/s", "rad/s", "rad"};
  std::string out;
  for (int i = 0; i < model::kNx; ++i) {
    out += (i == 0 ? "|" : ", |") + std::string(kStateName[i]) + "| <= " + num(kInitialLimit[i]) +
           " " + kUnit[i];
  }
  return out;
}

std::vector<Rule> make_rules() {
  std::vector<Rule> t;
  t.push_back({"gust.repeat_s", "0 (one gust) or at least the gust's length 1 / gust.frequency_hz",
               [](ConfigReader& r, const Scenario& s) {
                 if (s.gust.repeat_s > 0.0 && s.gust.repeat_s < 1.0 / s.gust.frequency_hz) {
                   r.fail("gust.repeat_s", "expected 0 (one gust) or at least the gust's length " +
                                               num(1.0 / s.gust.frequency_hz) +
                                               " s (1 / gust.frequency_hz): gusts do not overlap");
                 }
               }});
  t.push_back(
      {"gust.repeat_count", "only with gust.repeat_s > 0", [](ConfigReader& r, const Scenario& s) {
         if (s.gust.repeat_count > 0 && s.gust.repeat_s == 0.0)
           r.fail("gust.repeat_count", "expected gust.repeat_s > 0 with it (the gusts' period)");
       }});
  t.push_back({"initial_state", initial_limits_text(), [](ConfigReader& r, const Scenario& s) {
                 for (int i = 0; i < model::kNx; ++i) {
                   if (std::fabs(s.initial_state[i]) > kInitialLimit[i]) {
                     r.fail("initial_state", "expected |" + std::string(kStateName[i]) +
                                                 "| (entry " + std::to_string(i + 1) +
                                                 ") <= " + limit_text(kInitialLimit[i]));
                   }
                 }
               }});
  t.push_back({"controller.wbar", "> 0 not with scheme " + schemes_with(&SchemeInfo::nominal),
               [](ConfigReader& r, const Scenario& s) {
                 const ControllerConfig& c = s.controller;
                 if (!c.wbar_online && c.wbar > 0.0 && scheme_info(s).nominal) {
                   r.fail("controller.wbar",
                          "nominal nmpc uses no bound: expected 0 or use robust_nmpc");
                 }
               }});
  t.push_back({"controller.wbar",
               "online only with scheme " + schemes_with(&SchemeInfo::indi_coupled),
               [](ConfigReader& r, const Scenario& s) {
                 if (s.controller.wbar_online && !scheme_info(s).indi_coupled) {
                   r.fail("controller.wbar", "'online' needs scheme " +
                                                 schemes_with(&SchemeInfo::indi_coupled) +
                                                 " (the residue comes from INDI)");
                 }
               }});
  t.push_back({"controller.model_correction.law",
               "rls only with scheme " + schemes_with(&SchemeInfo::indi_coupled),
               [](ConfigReader& r, const Scenario& s) {
                 if (s.controller.model_correction.on() && !scheme_info(s).indi_coupled) {
                   r.fail("controller.model_correction.law",
                          "'rls' needs scheme " + schemes_with(&SchemeInfo::indi_coupled) +
                              " (the estimate comes from INDI)");
                 }
               }});
  t.push_back({"controller.model_correction.law", "rls only with controller.nmpc_period_ticks 1",
               [](ConfigReader& r, const Scenario& s) {
                 if (s.controller.model_correction.on() && s.controller.nmpc_period_ticks != 1) {
                   r.fail("controller.model_correction.law",
                          "expected controller.nmpc_period_ticks 1: INDI and the worker update "
                          "the estimate on the same ticks");
                 }
               }});
  t.push_back(
      {"controller.margin_deg", "<= controller.limit_deg", [](ConfigReader& r, const Scenario& s) {
         if (s.controller.tightening.margin_deg > s.controller.tightening.limit_deg)
           r.fail("controller.margin_deg", "expected <= controller.limit_deg");
       }});
  t.push_back({"sensors.delay_ms", "a whole number of milliseconds (1 kHz samples)",
               [](ConfigReader& r, const Scenario& s) {
                 if (s.sensors.delay_ms != std::floor(s.sensors.delay_ms)) {
                   r.fail("sensors.delay_ms",
                          "expected a whole number of milliseconds (1 kHz samples)");
                 }
               }});
  t.push_back({"sensors.gust_preview",
               "given exactly when the scheme is " + schemes_with(&SchemeInfo::needs_preview),
               [](ConfigReader& r, const Scenario& s) {
                 const std::string k = "sensors.gust_preview";
                 const std::string who = schemes_with(&SchemeInfo::needs_preview);
                 if (!s.sensors.gust_preview.on && scheme_info(s).needs_preview) {
                   r.fail(k, "a section (lead_ms or distance_m, noise_fraction, ...): scheme " +
                                 who + " predicts with the gust sensor it describes");
                 }
                 if (s.sensors.gust_preview.on && !scheme_info(s).needs_preview) {
                   r.fail(k, "no section: only scheme " + who + " uses a gust preview");
                 }
               }});
  t.push_back({"sensors.gust_preview", "exactly one of lead_ms and distance_m",
               [](ConfigReader& r, const Scenario& s) {
                 const std::string k = "sensors.gust_preview";
                 if (!s.sensors.gust_preview.on) return;
                 if (r.has(k + ".lead_ms") == r.has(k + ".distance_m"))
                   r.fail(k, "exactly one of lead_ms and distance_m");
               }});
  t.push_back({"sensors.gust_preview.rate_hz",
               "a divisor of 1000 (the sensor reports on 1 kHz plant samples)",
               [](ConfigReader& r, const Scenario& s) {
                 const double period = 1000.0 / s.sensors.gust_preview.rate_hz;  // [samples]
                 if (std::fabs(period - std::round(period)) > 1e-9) {
                   r.fail("sensors.gust_preview.rate_hz",
                          "a divisor of 1000 (the sensor reports on 1 kHz plant samples)");
                 }
               }});
  t.push_back({"sensors.gust_preview.stale_ms", "at least the report period 1000 / rate_hz ms",
               [](ConfigReader& r, const Scenario& s) {
                 const GustPreviewConfig& g = s.sensors.gust_preview;
                 if (g.stale_ms < 1000.0 / g.rate_hz) {
                   r.fail("sensors.gust_preview.stale_ms",
                          "at least the report period 1000 / rate_hz ms");
                 }
               }});
  return t;
}

}  // namespace

const std::vector<Key>& keys() {
  static const std::vector<Key> t = make_keys();
  return t;
}

const std::vector<Rule>& rules() {
  static const std::vector<Rule> t = make_rules();
  return t;
}

}  // namespace gustguard::scenario::detail

namespace gustguard::scenario {

std::vector<KeyDoc> key_docs() {
  std::vector<KeyDoc> out;
  for (const detail::Key& k : detail::keys()) {
    out.push_back({k.name, k.type, k.unit, k.rule, k.default_text, k.when, k.help});
  }
  return out;
}

std::vector<RuleDoc> rule_docs() {
  std::vector<RuleDoc> out;
  for (const detail::Rule& r : detail::rules()) out.push_back({r.key, r.text});
  return out;
}

bool is_declared(const std::string& key) {
  for (const detail::Key& k : detail::keys()) {
    if (key == k.name) return true;
    if (k.map && key.rfind(k.name + ".", 0) == 0) return true;
  }
  return false;
}

void require_declared(const std::set<std::string>& read) {
  for (const std::string& k : read) {
    bool parent = false;
    for (const detail::Key& e : detail::keys()) parent = parent || e.name.rfind(k + ".", 0) == 0;
    if (!parent && !is_declared(k)) {
      throw std::logic_error("load_scenario read the key '" + k +
                             "', which the key table (libs/scenario/src/keys.cpp) does not "
                             "declare");
    }
  }
}

namespace {
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}
std::string yes(bool b) { return b ? "yes" : ""; }
}  // namespace

std::string scenario_keys_markdown() {
  std::ostringstream md;
  md << "# Scenario keys\n\n"
        "<!-- Generated: build/bin/gustguard-sim --scenario-keys-md > docs/scenario.md "
        "(unit.ScenarioKeys.DocsPageIsTheTable fails when this page differs). -->\n\n"
        "A scenario is a YAML file (`deploy/scenarios/`); every key below may be given, nested "
        "by its dots (`controller.wbar` is `wbar:` under `controller:`), and any other key is "
        "refused naming the file, the key, its line and what was expected. A key that is absent "
        "takes its default; `gustguard-sim` and, in a distributed run, `gustguard-logger` write "
        "the scenario as "
        "loaded, defaults filled in, into `manifest.json`. The table is "
        "`libs/scenario/src/keys.cpp` "
        "(docs/extending.md).\n\n"
        "## Keys\n\n"
        "| key | type | unit | range or words | default | read when | what it is |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const detail::Key& k : detail::keys()) {
    md << "| `" << k.name << "` | " << k.type << " | " << cell(k.unit) << " | " << cell(k.rule)
       << " | " << cell(k.default_text) << " | " << cell(k.when) << " | " << cell(k.help) << " |\n";
  }
  md << "\n## Rules across keys\n\n"
        "Checked as the key is read (`libs/scenario/src/keys.cpp`, beside the table); the error "
        "names the key.\n\n"
        "| key | rule |\n|---|---|\n";
  for (const detail::Rule& r : detail::rules()) {
    md << "| `" << r.key << "` | " << cell(r.text) << " |\n";
  }
  md << "\n## Schemes\n\n"
        "`controller.scheme` takes one of these (`libs/scenario/src/schemes.cpp`). *Staged*: "
        "INDI, the NMPC worker and the bound (a plan drives the flap); *distributed*: the "
        "services run it (`deploy/launch.sh`), else `gustguard-sim` only; *INDI-coupled*: "
        "`controller.wbar: online` and `controller.model_correction.law: rls` allowed; "
        "*nominal*: `controller.wbar` must be 0; *estimate*: the worker predicts with INDI's "
        "estimate; *INDI adds*: INDI adds its estimate to the plan's input; *preview*: needs "
        "`sensors.gust_preview`.\n\n"
        "| scheme | staged | distributed | INDI-coupled | nominal | estimate | INDI adds | preview "
        "| what it is |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const SchemeInfo& e : schemes()) {
    md << "| `" << e.name << "` | " << yes(e.staged()) << " | " << yes(e.distributable) << " | "
       << yes(e.indi_coupled) << " | " << yes(e.nominal) << " | " << yes(e.uses_estimate) << " | "
       << yes(e.indi_compensates) << " | " << yes(e.needs_preview) << " | " << cell(e.help)
       << " |\n";
  }
  return md.str();
}

}  // namespace gustguard::scenario
