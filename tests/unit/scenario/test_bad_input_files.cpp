// Bad scenario and parameter files are refused before anything runs, with one message that names
// the file, the key, its line and what was expected; gustguard-sim exits 2 on them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "scenario_files.hpp"

namespace fs = std::filesystem;
using gustguard::config::ConfigError;
using gustguard::scenario::load_scenario;

namespace {

class ScenarioValidation : public ScenarioFiles {};

const std::string kGood =
    "duration_s: 1.0\n"
    "gust:\n"
    "  amplitude_mps: 4\n"
    "  frequency_hz: 2\n"
    "controller:\n"
    "  scheme: open_loop\n";

std::string paper_params_text() {
  std::ifstream in(std::string(GUSTGUARD_SOURCE_DIR) + "/deploy/params/paper.yaml");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

}  // namespace

TEST_F(ScenarioValidation, GoodScenarioLoadsWithDefaults) {
  const auto s = load_scenario(write("good.yaml", kGood));
  EXPECT_EQ(s.name, "good");
  EXPECT_DOUBLE_EQ(s.duration_s, 1.0);
  EXPECT_DOUBLE_EQ(s.gust.start_s, 0.0);
  EXPECT_EQ(s.controller.scheme, "open_loop");
  EXPECT_EQ(s.params.name, "paper");
  EXPECT_NEAR(s.params.x_a(), 0.3313667, 1e-7);
  EXPECT_NEAR(s.params.I_a(), 0.0558004, 1e-7);
}

TEST_F(ScenarioValidation, UnknownKeyIsRefused) {
  expect_refused(kGood + "gust_size: 3\n", "gust_size", 7, "unknown key");
  expect_refused(replace(kGood, "  frequency_hz: 2\n", "  frequency_hz: 2\n  phase: 1\n"),
                 "gust.phase", 5, "unknown key");
}

TEST_F(ScenarioValidation, WrongTypeIsRefused) {
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: long"), "duration_s", 1,
                 "expected a number");
  expect_refused(replace(kGood, "  amplitude_mps: 4", "  amplitude_mps: [4, 5]"),
                 "gust.amplitude_mps", 3, "expected a number");
  expect_refused(replace(kGood, "scheme: open_loop", "scheme: pid"), "controller.scheme", 6,
                 "one of");
}

TEST_F(ScenarioValidation, MissingRequiredValueIsRefused) {
  expect_refused(replace(kGood, "duration_s: 1.0\n", ""), "duration_s", 0, "required");
}

TEST_F(ScenarioValidation, OutOfRangeValuesAreRefused) {
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: 0"), "duration_s", 1,
                 "(0, 604800]");
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: -2"), "duration_s", 1,
                 "(0, 604800]");
  expect_refused(replace(kGood, "amplitude_mps: 4", "amplitude_mps: -1"), "gust.amplitude_mps", 3,
                 "[0, 50]");
  expect_refused(replace(kGood, "frequency_hz: 2", "frequency_hz: 0"), "gust.frequency_hz", 4,
                 "(0, 100]");
}

TEST_F(ScenarioValidation, NonFiniteNumbersAreRefused) {
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: .inf"), "duration_s", 1, "finite");
  expect_refused(replace(kGood, "amplitude_mps: 4", "amplitude_mps: .nan"), "gust.amplitude_mps", 3,
                 "finite");
  expect_refused(replace(kGood, "amplitude_mps: 4", "amplitude_mps: nan"), "gust.amplitude_mps", 3,
                 "finite");
}

TEST_F(ScenarioValidation, MissingFileNamesThePath) {
  const std::string path = (dir_ / "nope.yaml").string();
  try {
    load_scenario(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST_F(ScenarioValidation, BadParameterFileNamesThatFile) {
  const std::string good = paper_params_text();
  struct Case {
    std::string from, to, key, expected;
  } cases[] = {
      {"m_t:      {value: 12.387,", "m_t:      {value: -12.387,", "m_t.value", "> 0"},
      {"m_w:      {value: 2.049,", "m_w:      {value: .nan,", "m_w.value", "finite"},
      {"U:        {value: 15,", "U:        {value: fast,", "U.value", "expected a number"},
      {"c_h:      {value: 27.43,", "c_hh:     {value: 27.43,", "c_h.value", "required"},
      {"w_c:      {value: 60,", "w_c:      {value: 60, color: red,", "w_c.color", "unknown key"},
  };
  for (const Case& c : cases) {
    const std::string params = write("bad_params.yaml", replace(good, c.from, c.to));
    const std::string scen = write("s.yaml", kGood + "parameters: " + params + "\n");
    try {
      load_scenario(scen);
      FAIL() << c.to;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), params) << e.what();
      EXPECT_EQ(e.key(), c.key) << e.what();
      // A missing key has no line of its own; every other error points at its line.
      if (c.expected != "required") {
        EXPECT_GT(e.line(), 0) << e.what();
      }
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

TEST_F(ScenarioValidation, ParameterOverridesAreChecked) {
  const auto s = load_scenario(write("o.yaml", kGood + "parameter_overrides:\n  c_lb: 6.716\n"));
  EXPECT_DOUBLE_EQ(s.params.c_lb, 6.716);
  try {
    load_scenario(write("o2.yaml", kGood + "parameter_overrides:\n  m_t: -1\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "parameter_overrides.m_t");
  }
  try {
    load_scenario(write("o3.yaml", kGood + "parameter_overrides:\n  wingspan: 3\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "parameter_overrides.wingspan");
  }
}

TEST_F(ScenarioValidation, PlantOverridesChangeThePlantAloneAndKaIsAListOfFive) {
  const auto s =
      load_scenario(write("p.yaml", kGood + "parameter_overrides:\n  c_lb: 6.716\n"
                                            "plant:\n  parameter_overrides:\n"
                                            "    c_mb: -0.3175\n"
                                            "    k_a: [2.256, -22.1, 1315.5, -8580, 17289.7]\n"));
  // The model has the top-level overrides only; the plant has both.
  EXPECT_DOUBLE_EQ(s.params.c_lb, 6.716);
  EXPECT_DOUBLE_EQ(s.params.c_mb, -0.635);
  EXPECT_DOUBLE_EQ(s.params.k_a[0], 2.82);
  const auto p = s.plant_params();
  EXPECT_DOUBLE_EQ(p.c_lb, 6.716);
  EXPECT_DOUBLE_EQ(p.c_mb, -0.3175);
  EXPECT_DOUBLE_EQ(p.k_a[0], 2.256);
  EXPECT_DOUBLE_EQ(p.k_a[4], 17289.7);
  EXPECT_TRUE(s.plant_differs());
  // The manifest's dump gives k_a back as its list.
  const nlohmann::json j = gustguard::scenario::to_json(s);
  EXPECT_EQ(j["plant"]["parameter_overrides"]["k_a"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["plant"]["parameter_overrides"]["c_mb"].get<double>(), -0.3175);
  EXPECT_FALSE(load_scenario(write("q.yaml", kGood)).plant_differs());
}

TEST_F(ScenarioValidation, BadPlantOverridesNameTheirKey) {
  expect_refused(kGood + "plant:\n  parameter_overrides:\n    w_c: -3\n",
                 "plant.parameter_overrides.w_c", 0, "expected a number");
  expect_refused(kGood + "plant:\n  parameter_overrides:\n    span: 3\n",
                 "plant.parameter_overrides.span", 0, "k_a (a list of five)");
  expect_refused(kGood + "plant:\n  parameter_overrides:\n    k_a: [1, 2, 3]\n",
                 "plant.parameter_overrides.k_a", 0, "5");
  expect_refused(kGood + "plant:\n  parameter_overrides:\n    k_a: [-1, 0, 0, 0, 0]\n",
                 "plant.parameter_overrides.k_a", 0, "k_a[0] > 0");
  expect_refused(kGood + "plant:\n  gain: 3\n", "plant.gain", 0, "");
}

TEST_F(ScenarioValidation, SimulatorExitsTwoWithTheMessage) {
  const std::string sim = std::string(GUSTGUARD_BINARY_DIR) + "/bin/gustguard-sim";
  const std::string bad = write("bad.yaml", replace(kGood, "duration_s: 1.0", "duration_s: -1"));
  const std::string missing = (dir_ / "missing.yaml").string();
  for (const std::string& path : {bad, missing}) {
    const std::string cmd =
        sim + " --scenario " + path + " --out " + (dir_ / "out").string() + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    std::array<char, 512> buf{};
    while (fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
    const int status = pclose(p);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << out;
    EXPECT_NE(out.find(path), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "nothing may run on a bad file";
  }
}

TEST_F(ScenarioValidation, DirectoryIsRefused) {
  for (const std::string& path : {dir_.string(), std::string("/dev/null")}) {
    try {
      load_scenario(path);
      FAIL() << path << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find("expected a YAML file"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ScenarioValidation, KeyGivenTwiceIsRefused) {
  expect_refused(kGood + "duration_s: 2.0\n", "duration_s", 7, "given twice (first at line 1)");
  expect_refused(replace(kGood, "  frequency_hz: 2\n", "  frequency_hz: 2\n  frequency_hz: 3\n"),
                 "gust.frequency_hz", 5, "given twice (first at line 4)");
  // The parameter file too.
  const std::string params = write(
      "twice.yaml", paper_params_text() + "U:        {value: 16, unit: m/s, source: twice}\n");
  try {
    load_scenario(write("s.yaml", kGood + "parameters: " + params + "\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), params) << e.what();
    EXPECT_EQ(e.key(), "U") << e.what();
    EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
  }
}

TEST_F(ScenarioValidation, HorizonBeyondThePlanSampleIsRefused) {
  // A plan sample holds at most 32 steps; 33 was once clamped while the manifest said 33.
  expect_refused(kGood + "  horizon_steps: 33\n", "controller.horizon_steps", 7, "[1, 32]");
  EXPECT_EQ(
      load_scenario(write("h.yaml", kGood + "  horizon_steps: 32\n")).controller.nmpc.horizon_steps,
      32);
}

TEST_F(ScenarioValidation, StaleCommandRuleCannotBeSwitchedOff) {
  // 1e300 ms of hold would never zero a stale command.
  expect_refused(kGood + "realtime:\n  command_hold_ms: 1e300\n", "realtime.command_hold_ms", 8,
                 "(0, 1000]");
}

namespace {
// Every numeric leaf of the scenario as the manifest records it ("a.b.c"), lists as one key.
void numeric_keys(const nlohmann::json& j, const std::string& prefix,
                  std::vector<std::pair<std::string, size_t>>* out) {
  for (const auto& [k, v] : j.items()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object()) {
      numeric_keys(v, key, out);
    } else if (v.is_number()) {
      out->emplace_back(key, 0);
    } else if (v.is_array() && !v.empty() && v[0].is_number()) {
      out->emplace_back(key, v.size());
    }
  }
}
}  // namespace

TEST_F(ScenarioValidation, EveryNumberHasABoundedRange) {
  // Each scheme, so that its own keys are there too.
  for (const std::string& scheme : gustguard::scenario::known_schemes()) {
    std::string base = replace(kGood, "scheme: open_loop", "scheme: " + scheme);
    // preview_nmpc needs its sensor, whose keys are numbers too.
    if (scheme == "preview_nmpc") base += "sensors:\n  gust_preview: {lead_ms: 50}\n";
    const auto s = load_scenario(write("base.yaml", base));
    std::vector<std::pair<std::string, size_t>> keys;
    numeric_keys(gustguard::scenario::to_json(s), "", &keys);
    ASSERT_GT(keys.size(), 30u);
    for (const auto& [key, size] : keys) {
      if (key == "dt_s") continue;  // fixed (1 kHz), not a key of the file
      for (const char* huge : {"1e300", "-1e300"}) {
        YAML::Node n = YAML::Load(base);
        std::vector<std::string> parts;
        std::stringstream ks(key);
        for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
        YAML::Node leaf;
        leaf.reset(n);
        for (size_t i = 0; i + 1 < parts.size(); ++i) {
          YAML::Node next = leaf[parts[i]];
          leaf.reset(next);
        }
        if (size == 0) {
          leaf[parts.back()] = huge;
        } else {
          std::vector<std::string> v(size, "0");
          v[size - 1] = huge;
          leaf[parts.back()] = v;
        }
        YAML::Emitter e;
        e << n;
        const std::string path = write("huge.yaml", e.c_str());
        try {
          load_scenario(path);
          ADD_FAILURE() << scheme << ": " << key << ": " << huge << " accepted";
        } catch (const ConfigError& err) {
          EXPECT_EQ(err.key().substr(0, key.size()), key) << scheme << ": " << err.what();
          EXPECT_EQ(std::string(err.what()).find("unknown key"), std::string::npos) << err.what();
        }
      }
    }
  }
}

TEST_F(ScenarioValidation, UntilStoppedAndARepeatedGustAreRead) {
  const auto s = load_scenario(write(
      "long.yaml",
      replace(replace(kGood, "duration_s: 1.0", "duration_s: until_stopped"), "  frequency_hz: 2\n",
              "  frequency_hz: 2\n  repeat_s: 30\n  repeat_count: 4\n")));
  EXPECT_TRUE(s.open_ended);
  EXPECT_DOUBLE_EQ(s.duration_s, gustguard::scenario::kMaxDurationS);
  EXPECT_DOUBLE_EQ(s.gust.repeat_s, 30.0);
  EXPECT_EQ(s.gust.repeat_count, 4);
  const auto once = load_scenario(write("once.yaml", kGood));
  EXPECT_FALSE(once.open_ended);
  EXPECT_FALSE(once.gust.repeats());
}

TEST_F(ScenarioValidation, BadRepeatsAndDurationsNameTheirKey) {
  // A gust of 0.5 s cannot come every 0.4 s.
  expect_refused(replace(kGood, "  frequency_hz: 2\n", "  frequency_hz: 2\n  repeat_s: 0.4\n"),
                 "gust.repeat_s", 5, "at least the gust's length 0.5 s");
  expect_refused(replace(kGood, "  frequency_hz: 2\n", "  frequency_hz: 2\n  repeat_count: 3\n"),
                 "gust.repeat_count", 5, "gust.repeat_s > 0");
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: forever"), "duration_s", 1,
                 "or 'until_stopped', got 'forever'");
  expect_refused(replace(kGood, "duration_s: 1.0", "duration_s: 604801"), "duration_s", 1,
                 "(0, 604800]");
}
