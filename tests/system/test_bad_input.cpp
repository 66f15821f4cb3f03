// Bad input outside the scenario loader's own tests: the executables and launch.sh refuse it with
// the file or option named and exit code 2, start nothing and write nothing outside --out.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "system_helpers.hpp"

using namespace gg_system;

namespace {

// Shell-quoted (appended piecewise: GCC 12's -Wrestrict misfires on "'" + s + "'").
std::string q(const fs::path& p) {
  std::string r(1, '\'');
  r += p.string();
  r += '\'';
  return r;
}

// Runs `cmd`; expects exit code 2 and every one of `words` in its output.
void expect_refused(const std::string& cmd, const std::vector<std::string>& words) {
  std::string out;
  const int rc = run(cmd, &out);
  EXPECT_EQ(rc, 2) << cmd << "\n" << out;
  for (const auto& w : words) EXPECT_NE(out.find(w), std::string::npos) << w << " in:\n" << out;
  EXPECT_EQ(out.find("unbound variable"), std::string::npos) << out;
  EXPECT_EQ(out.find("on domain"), std::string::npos) << "a run was started:\n" << out;
}

std::string launch(const fs::path& scenario, const std::string& rest) {
  return source_path("deploy/launch.sh") + " --scenario " + q(scenario) + " --bin " +
         q(fs::path(GUSTGUARD_BINARY_DIR) / "bin") + " " + rest;
}

// The logger's run directory (the other services write none).
std::string out_option(const std::string& service, const fs::path& dir) {
  return service == "gustguard-logger" ? " --out " + q(dir) : std::string();
}

const char* const kServices[] = {"gustguard-plant", "gustguard-indi", "gustguard-nmpc",
                                 "gustguard-bound", "gustguard-logger"};

}  // namespace

TEST(BadInput, ScenarioThatIsADirectoryIsRefused) {
  TempDir tmp("bad-dir");
  const fs::path dir = tmp.path() / "scenario.yaml";
  fs::create_directories(dir);
  test_domain(10);  // the loopback profile, should a service get as far as DDS
  expect_refused(bin("gustguard-sim") + " --scenario " + q(dir) + " --out " + q(tmp.path() / "o"),
                 {dir.string(), "directory"});
  for (const char* s : kServices) {
    expect_refused(
        bin(s) + " --domain 0" + out_option(s, tmp.path() / "o") + " --scenario " + q(dir),
        {dir.string(), "directory"});
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "o"));
}

TEST(BadInput, QosFileFastDdsCannotParseIsRefused) {
  TempDir tmp("bad-qos");
  const fs::path scenario = write_scenario(tmp.path(), "s", "open_loop", 1.0);
  const int domain = test_domain(10);
  const fs::path garbage = tmp.path() / "garbage.xml";
  std::ofstream(garbage) << "<dds><profiles><participant profile_name=\"x\" is_default_profile=";
  const fs::path no_default = tmp.path() / "no-default.xml";
  {
    // Valid XML, but no default participant profile: Fast DDS would fall back to its built-in
    // transports (every interface).
    std::ifstream in(source_path("deploy/qos/loopback.xml"));
    std::string xml((std::istreambuf_iterator<char>(in)), {});
    const std::string flag = " is_default_profile=\"true\"";
    xml.erase(xml.find(flag), flag.size());
    std::ofstream(no_default) << xml;
  }
  for (const fs::path& file : {garbage, no_default, tmp.path() / "missing.xml", tmp.path()}) {
    for (const char* s : kServices) {
      expect_refused("FASTRTPS_DEFAULT_PROFILES_FILE=" + q(file) + " " + bin(s) + " --domain " +
                         std::to_string(domain) + out_option(s, tmp.path() / "o") + " --scenario " +
                         q(scenario),
                     {file.string()});
    }
    expect_refused("FASTRTPS_DEFAULT_PROFILES_FILE=" + q(file) + " " +
                       launch(scenario, "--out " + q(tmp.path() / "run")),
                   {file.string()});
  }
  expect_refused("GUSTGUARD_PARTICIPANT_PROFILE=gg.participant.nowhere " +
                     launch(scenario, "--out " + q(tmp.path() / "run")),
                 {"gg.participant.nowhere", "loopback.xml"});
  EXPECT_FALSE(fs::exists(tmp.path() / "run" / "log.db"));
  remove_orphan_port_files(domain);
}

TEST(BadInput, LaunchOptionsAreChecked) {
  TempDir tmp("bad-launch");
  const fs::path scenario = write_scenario(tmp.path(), "s", "open_loop", 1.0);
  const std::string out = " --out " + q(tmp.path() / "run");
  expect_refused(launch(scenario, "--domain abc" + out), {"--domain", "abc"});
  expect_refused(launch(scenario, "--domain 233" + out), {"--domain", "233"});
  expect_refused(launch(scenario, "--clock fast" + out), {"--clock", "fast"});
  expect_refused(launch(scenario, "--log-level loud" + out), {"--log-level", "loud"});
  expect_refused(launch(scenario, "--services plant,pilot" + out), {"--services", "pilot"});
  expect_refused(launch(scenario, "--services plant,plant" + out), {"--services", "twice"});
  expect_refused(launch(scenario, "--restart plant" + out), {"--restart", "plant"});
  expect_refused(launch(scenario, "--restart top" + out), {"--restart", "top"});
  expect_refused(launch(scenario, "--restart-delay-s soon" + out), {"--restart-delay-s", "soon"});
  expect_refused(launch(scenario, "--worker-priority 100" + out), {"--worker-priority"});
  expect_refused(launch(scenario, "--bin " + q(tmp.path() / "nobin") + out), {"nobin"});
  expect_refused(launch(scenario, out + " --domain"), {"--domain needs a value"});
  expect_refused(launch(tmp.path(), out), {tmp.path().string(), "not a file"});
  expect_refused(launch(tmp.path() / "none.yaml", out), {"none.yaml", "no such file"});
  EXPECT_FALSE(fs::exists(tmp.path() / "run")) << "a refused run wrote its directory";
}

// A malformed run key (docs/security.md, "The run key"): launch.sh and every service refuse it,
// naming the variable and what was expected, before anything starts.
TEST(BadInput, MalformedRunKeyIsRefused) {
  TempDir tmp("bad-key");
  const fs::path scenario = write_scenario(tmp.path(), "s", "open_loop", 1.0);
  for (const char* key : {"xyz", "000102030405060708090a0b0c0d0e0f00"}) {
    const std::string env = std::string("GUSTGUARD_RUN_KEY=") + key + " ";
    expect_refused(env + launch(scenario, "--out " + q(tmp.path() / "run")),
                   {"GUSTGUARD_RUN_KEY", "32 hex digits"});
    for (const char* svc : kServices)
      expect_refused(env + bin(svc) + " --scenario " + q(scenario) +
                         out_option(svc, tmp.path() / "svc") + " --check-config",
                     {"GUSTGUARD_RUN_KEY", "32 hex digits"});
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "run")) << "a refused run wrote its directory";
}

TEST(BadInput, LaunchWritesNothingOutsideOut) {
  TempDir tmp("bad-out");
  const fs::path scenario = write_scenario(tmp.path(), "s", "open_loop", 1.0);
  // Once: --out /proc/nope wrote services.txt and manifest.json into / and removed /log.db.
  for (const char* f : {"/services.txt", "/manifest.json"}) ASSERT_FALSE(fs::exists(f)) << f;
  expect_refused(launch(scenario, "--out /proc/nope"), {"/proc/nope"});
  for (const char* f : {"/services.txt", "/manifest.json", "/logs"})
    EXPECT_FALSE(fs::exists(f)) << f;
  const fs::path file = tmp.path() / "a-file";
  std::ofstream(file) << "x";
  expect_refused(launch(scenario, "--out " + q(file)), {file.string(), "not a directory"});
  expect_refused(launch(scenario, "--out " + q(file / "below")), {(file / "below").string()});
  EXPECT_EQ(read_file(file), "x");
}

TEST(BadInput, LaunchRefusesAScenarioTheServicesWouldRefuse) {
  TempDir tmp("bad-scenario");
  const fs::path twice = write_scenario(tmp.path(), "twice", "open_loop", 1.0, "  scheme: nmpc\n");
  const fs::path horizon =
      write_scenario(tmp.path(), "horizon", "indi_robust_nmpc", 1.0, "  horizon_steps: 33\n");
  const fs::path damper = write_scenario(tmp.path(), "damper", "pitch_damper", 1.0);
  expect_refused(launch(twice, "--out " + q(tmp.path() / "r1")),
                 {twice.string(), "controller.scheme", "given twice"});
  expect_refused(launch(horizon, "--out " + q(tmp.path() / "r2")),
                 {horizon.string(), "controller.horizon_steps", "[1, 32]"});
  expect_refused(launch(damper, "--out " + q(tmp.path() / "r3")), {"pitch_damper", "in-process"});
  for (const char* r : {"r1", "r2", "r3"}) EXPECT_FALSE(fs::exists(tmp.path() / r / "log.db")) << r;
}
