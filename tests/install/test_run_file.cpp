// The run file (deploy/launch/run-file.sh): the launcher of the plant's host writes the run's
// domain, run key, scenario, clock and security into one file; another launcher started with
// only that file (and the services it runs) joins the run. Here both launchers are on loopback:
// the lockstep trajectory equals gustguard-sim's to the bit.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

std::string launch_sh() { return source_path("deploy/launch.sh"); }
std::string bin_dir() { return (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string(); }

bool built() {
  for (const char* exe : {"gustguard-sim", "gustguard-plant", "gustguard-indi", "gustguard-nmpc",
                          "gustguard-bound", "gustguard-logger"})
    if (!have(exe)) return false;
  return true;
}

}  // namespace

TEST(RunFile, WorkerJoinsFromTheOtherLaunchersRunFile) {
  if (!built()) GTEST_SKIP() << "services not built";
  TempDir tmp("run-file");
  const fs::path scenario =
      write_scenario(tmp.path(), "runfile", "indi_robust_nmpc", 2.0, "  wbar: online\n");
  std::string out;
  ASSERT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                    " --out " + (tmp.path() / "sim").string() + " 2>&1",
                &out),
            0)
      << out;
  const int domain = test_domain(39);
  const fs::path run_file = tmp.path() / "run.env", a = tmp.path() / "run-a",
                 b = tmp.path() / "run-b";
  unsetenv("GUSTGUARD_RUN_KEY");
  int rc_a = -1, rc_b = -1;
  {
    Child la({"/bin/bash", launch_sh(), "--scenario", scenario.string(), "--out", a.string(),
              "--domain", std::to_string(domain), "--bin", bin_dir(), "--services",
              "logger,bound,indi,plant", "--write-run-file", run_file.string()},
             tmp.path() / "launch-a.log");
    for (int i = 0; i < 1200 && !fs::exists(run_file) && la.wait(0.0) < 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(run_file)) << read_file(tmp.path() / "launch-a.log");
    // B is given the file and its own services, nothing else of the run.
    Child lb({"/bin/bash", launch_sh(), "--run-file", run_file.string(), "--scenario",
              scenario.string(), "--only", "nmpc", "--out", b.string(), "--bin", bin_dir()},
             tmp.path() / "launch-b.log");
    rc_a = la.wait(240.0);
    rc_b = lb.wait(60.0);
  }
  ASSERT_EQ(rc_a, 0) << read_file(tmp.path() / "launch-a.log");
  ASSERT_EQ(rc_b, 0) << read_file(tmp.path() / "launch-b.log");
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv", a / "trajectory.csv", "run file");
  const std::string text = read_file(run_file);
  EXPECT_NE(text.find("domain=" + std::to_string(domain) + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("scenario=runfile.yaml\n"), std::string::npos) << text;
  EXPECT_NE(text.find("clock=lockstep\n"), std::string::npos) << text;
  EXPECT_NE(text.find("run_key="), std::string::npos) << text;
  struct stat st {};
  ASSERT_EQ(stat(run_file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 077, 0u) << "the run file holds the run key: owner only";
  // B's run directory: its worker's log and supervision record.
  EXPECT_TRUE(fs::exists(b / "logs" / "nmpc.log"));
  EXPECT_TRUE(fs::exists(b / "supervision.json"));
  EXPECT_NE(read_file(tmp.path() / "launch-b.log").find("on domain " + std::to_string(domain)),
            std::string::npos)
      << read_file(tmp.path() / "launch-b.log");
  remove_orphan_port_files(domain);
}

// A run file that does not describe this host's scenario, or is not complete, starts nothing.
TEST(RunFile, RefusesAScenarioThatIsNotTheRunsAndAnIncompleteFile) {
  TempDir tmp("run-file-bad");
  const fs::path scenario = tmp.path() / "openloop_g4.yaml";
  {
    std::ifstream in(source_path("deploy/scenarios/openloop_g4.yaml"));
    std::ofstream(scenario) << in.rdbuf() << "# changed on this host\n";
  }
  const fs::path f = tmp.path() / "run.env";
  std::ofstream(f) << "domain=150\nrun_key=00112233445566778899aabbccddeeff\n"
                   << "scenario=openloop_g4.yaml\nscenario_sha256=" << std::string(64, '0')
                   << "\nclock=lockstep\nsecure=0\n";
  std::string out;
  const std::string base = launch_sh() + " --only plant --out " + (tmp.path() / "o").string() +
                           " --bin " + bin_dir() + " --run-file " + f.string();
  // The installed scenario of that name (the checkout's here) has another sha256.
  EXPECT_EQ(run(base + " 2>&1", &out), 2) << out;
  EXPECT_NE(out.find("not the run's scenario openloop_g4.yaml"), std::string::npos) << out;
  EXPECT_EQ(run(base + " --scenario " + scenario.string() + " 2>&1", &out), 2) << out;
  EXPECT_NE(out.find("sha256 differs"), std::string::npos) << out;
  std::ofstream(f) << "domain=150\nclock=lockstep\n";
  EXPECT_EQ(run(base + " 2>&1", &out), 2) << out;
  EXPECT_NE(out.find("key 'run_key' is missing"), std::string::npos) << out;
  EXPECT_EQ(out.find("on domain"), std::string::npos) << "a run was started:\n" << out;
}
