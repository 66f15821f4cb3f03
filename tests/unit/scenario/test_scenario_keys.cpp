// The key table and the scheme table (libs/scenario/src/keys.cpp, schemes.cpp): docs/scenario.md
// is what the tables print, every declared key is read into its member and dumped back from it,
// an undeclared key is refused, and the scheme properties are what the checks use.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "gustguard/scenario/keys.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "scenario_files.hpp"

namespace {

using gustguard::scenario::KeyDoc;
using gustguard::scenario::load_scenario;
using gustguard::scenario::to_json;
using json = nlohmann::json;

json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  for (char& c : p) c = c == '.' ? '/' : c;
  return json::json_pointer(p);
}

// JSON is YAML: a scenario file from a JSON object.
std::string yaml(const json& j) { return j.dump() + "\n"; }

class ScenarioKeys : public ScenarioFiles {
 protected:
  // A file that reads `key` (its scheme and section given when it needs them) with `value`.
  json file_for(const KeyDoc& k, const json& value) {
    json j = {{"duration_s", 1.0}};
    std::string scheme;
    if (k.when.rfind("scheme ", 0) == 0) scheme = k.when.substr(7);
    if (k.when == "sensors.gust_preview given" || k.name == "sensors.gust_preview") {
      scheme = "preview_nmpc";
    }
    if (!scheme.empty()) j["controller"]["scheme"] = scheme;
    if (scheme == "preview_nmpc" && k.name != "sensors.gust_preview.distance_m") {
      j["sensors"]["gust_preview"]["lead_ms"] = 10.0;
    }
    if (k.name != "sensors.gust_preview") j[pointer(k.name)] = value;
    return j;
  }
};

// The page the docs index links is the tables' print: a key added without regenerating it (or
// an edit by hand) fails here. Regenerate: build/bin/gustguard-sim --scenario-keys-md >
// docs/scenario.md
TEST_F(ScenarioKeys, DocsPageIsTheTable) {
  std::ifstream in(std::string(GUSTGUARD_SOURCE_DIR) + "/docs/scenario.md");
  ASSERT_TRUE(in) << "docs/scenario.md is missing";
  std::stringstream page;
  page << in.rdbuf();
  EXPECT_EQ(page.str(), gustguard::scenario::scenario_keys_markdown())
      << "regenerate: build/bin/gustguard-sim --scenario-keys-md > docs/scenario.md";
}

// Every declared key, given in a file with its default (as the manifest dumps it), is read
// (finish() would refuse it as unknown otherwise), lands in its member and is dumped back as
// given. load_scenario also throws if it reads a key the table does not declare.
TEST_F(ScenarioKeys, EveryDeclaredKeyIsReadAndDumped) {
  const std::vector<KeyDoc> docs = gustguard::scenario::key_docs();
  ASSERT_GE(docs.size(), 60u);
  std::set<std::string> names;
  for (const KeyDoc& k : docs) {
    EXPECT_TRUE(names.insert(k.name).second) << k.name << " declared twice";
    EXPECT_FALSE(k.help.empty()) << k.name;
    EXPECT_FALSE(k.type.empty()) << k.name;
    EXPECT_FALSE(k.default_text.empty()) << k.name;
    EXPECT_TRUE(gustguard::scenario::is_declared(k.name)) << k.name;
  }
  for (const KeyDoc& k : docs) {
    SCOPED_TRACE(k.name);
    // A value the key takes: its dump in a scenario that reads it, but for the few keys without
    // a default to dump.
    json value;
    if (k.name == "description" || k.name == "name") {
      value = "some text";
    } else if (k.name == "duration_s") {
      value = 2.5;
    } else if (k.name == "sensors.gust_preview.distance_m") {
      value = 1.5;
    } else if (k.name == "sensors.gust_preview.lead_ms") {
      value = 20.0;
    } else if (k.name != "sensors.gust_preview") {
      const json base = to_json(load_scenario(write(yaml(file_for(k, json())))));
      ASSERT_TRUE(base.contains(pointer(k.name))) << base.dump();
      value = base[pointer(k.name)];
    }
    const std::string path = write(yaml(file_for(k, value)));
    gustguard::scenario::Scenario s;
    ASSERT_NO_THROW(s = load_scenario(path)) << yaml(file_for(k, value));
    if (k.name != "description" && k.name != "sensors.gust_preview") {
      EXPECT_EQ(to_json(s)[pointer(k.name)], value);
    }
  }
}

// A scenario of every key set away from its default dumps to a manifest whose scenario, loaded
// again, dumps the same: load_scenario and to_json agree key by key.
TEST_F(ScenarioKeys, ManifestLoadsBackToItself) {
  const std::string text = R"(name: all
description: every key away from its default
duration_s: 12
gust: {amplitude_mps: 3, frequency_hz: 1.5, start_s: 0.5, repeat_s: 2, repeat_count: 4}
summary: {window_s: 10}
parameters: paper
parameter_overrides: {U: 9, k_a: [1, 2, 3, 4, 5]}
plant: {parameter_overrides: {rho: 1.1}}
initial_state: [0.01, 0.02, 0, 0, 0]
controller:
  scheme: preview_nmpc
  nmpc_period_ticks: 1
  wbar: online
  horizon_steps: 20
  rk4_substeps: 4
  Q_u: 0.02
  slack_l1: 100
  slack_l2: 1000
  max_iterations: 40
  tolerance: 1.0e-5
  hessian: quasi_newton
  formulation: multiple_shooting
  model_correction: {law: rls, memory_s: 2}
  lipschitz: 12
  limit_deg: 18
  margin_deg: 4
  preview_nmpc: {law: preview, decay_s: 0.03, smooth_ms: 2, deadband_mps: 0.1}
indi: {filter_order: 1, filter_cutoff_hz: 40, filter_damping: 0.9, k_u: 3}
degraded: {law: zero_plan, input_weight_scale: 20}
bound: {window_s: 0.2, initial_wbar: 5}
sensors:
  noise_std: [0, 0.001, 0, 0.01, 0]
  delay_ms: 2
  seed: 7
  gust_preview: {distance_m: 1.5, noise_fraction: 0.1, bandwidth_hz: 50, rate_hz: 500, seed: 3,
                 stale_ms: 6, outage_start_s: 1, outage_s: 0.5}
realtime: {plan_deadline_periods: 2, command_hold_ms: 40, plan_max_age_ms: 100,
           solve_budget_ms: 6, plan_publish_phase_ms: 5, latency_compensation: false}
security: {dds: true}
)";
  const json first = to_json(load_scenario(write("a.yaml", text)));
  EXPECT_EQ(first["controller"]["hessian"], "quasi_newton");
  EXPECT_EQ(first["controller"]["preview_nmpc"]["smooth_ms"], 2.0);
  EXPECT_EQ(first["sensors"]["gust_preview"]["distance_m"], 1.5);
  EXPECT_FALSE(first["sensors"]["gust_preview"].contains("lead_ms"));
  json again = first;
  for (const char* derived : {"file", "until_stopped", "dt_s"}) again.erase(derived);
  const json second = to_json(load_scenario(write("b.yaml", yaml(again))));
  json a = first, b = second;
  a.erase("file");
  b.erase("file");
  EXPECT_EQ(a, b);
}

// The loader's own check: a key read around the table (here as if load_scenario had asked for
// controller.horizon) is refused naming it; parents of declared keys and keys under a declared
// map pass.
TEST_F(ScenarioKeys, AReadOfAnUndeclaredKeyThrows) {
  using gustguard::scenario::require_declared;
  EXPECT_NO_THROW(require_declared({"controller", "controller.wbar", "sensors.gust_preview",
                                    "parameter_overrides", "parameter_overrides.k_a"}));
  try {
    require_declared({"controller", "controller.horizon", "controller.wbar"});
    FAIL() << "accepted an undeclared read";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'controller.horizon'"), std::string::npos) << e.what();
  }
}

TEST_F(ScenarioKeys, UndeclaredKeyIsRefused) {
  EXPECT_FALSE(gustguard::scenario::is_declared("controller.horizon"));
  EXPECT_TRUE(gustguard::scenario::is_declared("parameter_overrides.U"));
  expect_refused("duration_s: 1\ncontroller: {scheme: nmpc, horizon: 10}\n", "controller.horizon",
                 2, "unknown key");
  // A scheme's own key is read with its scheme only.
  expect_refused("duration_s: 1\ncontroller: {scheme: nmpc, preview_nmpc: {smooth_ms: 1}}\n",
                 "controller.preview_nmpc", 2, "unknown key");
}

// The rules that name schemes take the names from the scheme table.
TEST_F(ScenarioKeys, SchemePropertiesDriveTheChecks) {
  using gustguard::scenario::SchemeInfo;
  std::vector<std::string> names;
  for (const SchemeInfo& e : gustguard::scenario::schemes()) names.push_back(e.name);
  EXPECT_EQ(names, gustguard::scenario::known_schemes());
  EXPECT_THROW(gustguard::scenario::scheme_info("no_such_scheme"), std::invalid_argument);
  const std::string coupled = gustguard::scenario::schemes_with(&SchemeInfo::indi_coupled);
  EXPECT_EQ(coupled, "indi_robust_nmpc, disturbance_aware_nmpc or preview_nmpc");
  for (const SchemeInfo& e : gustguard::scenario::schemes()) {
    SCOPED_TRACE(e.name);
    const std::string head = "duration_s: 1\ncontroller: {scheme: " + std::string(e.name);
    const std::string preview =
        e.needs_preview ? "sensors: {gust_preview: {lead_ms: 10}}\n" : std::string();
    const std::string online = head + ", wbar: online}\n" + preview;
    if (e.indi_coupled) {
      const auto s = load_scenario(write(online));
      EXPECT_TRUE(s.controller.wbar_online);
    } else {
      expect_refused(online, "controller.wbar", 2, "'online' needs scheme " + coupled);
    }
    const auto s = load_scenario(write(head + "}\n" + preview));
    EXPECT_EQ(s.uses_estimate(), e.uses_estimate);
    EXPECT_EQ(s.closed_loop(), e.builds != gustguard::scenario::SchemeClass::kOpenLoop);
    if (!e.needs_preview) {
      expect_refused(head + "}\nsensors: {gust_preview: {lead_ms: 10}}\n", "sensors.gust_preview",
                     3, "only scheme preview_nmpc uses a gust preview");
    }
  }
}

}  // namespace
