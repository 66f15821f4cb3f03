// The installed prefix on a host without the checkout (docs/architecture.md, "Several hosts"):
// `cmake --install` into a temporary prefix, the prefix moved elsewhere, the source and build
// trees hidden by a mount namespace (a tmpfs over each), and the headline scenario run with the
// installed launch.sh and the installed gustguard-sim. Both trajectories equal the build tree's
// gustguard-sim run to the bit, and the parameter set came from the moved prefix.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

const char* kHeadline = "indi_robust_nmpc_online_g4.yaml";

// Quoted for the shell (the paths are mkdtemp's and the checkout's: no quote in them).
std::string q(const fs::path& p) {
  std::string s = p.string();
  s.insert(s.begin(), '\'');
  s.push_back('\'');
  return s;
}

// The environment a program of the installed prefix gets: none of the overrides that could
// point it back at the checkout.
const char* kCleanEnv =
    "env -u GUSTGUARD_PARAMS_DIR -u GUSTGUARD_SCENARIOS_DIR -u GUSTGUARD_REFERENCE_DIR "
    "-u GUSTGUARD_TOOLS_DIR -u GUSTGUARD_BIN -u FASTRTPS_DEFAULT_PROFILES_FILE ";

bool inside(const fs::path& dir, const fs::path& root) {
  const std::string d = fs::weakly_canonical(dir).string() + "/";
  const std::string r = fs::weakly_canonical(root).string() + "/";
  return d.rfind(r, 0) == 0;
}

}  // namespace

TEST(Install, MovedPrefixRunsTheHeadlineWithTheSourceTreeHidden) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root (unshare -m, mount -t tmpfs)";
  if (!have("gustguard-sim") || !have("gustguard-nmpc")) GTEST_SKIP() << "not built yet";
  const fs::path src = GUSTGUARD_SOURCE_DIR, build = GUSTGUARD_BINARY_DIR;
  TempDir tmp("install");
  ASSERT_FALSE(inside(tmp.path(), src)) << "the temporary directory must be outside the checkout";

  // Installed into one prefix, then moved: nothing may depend on where it was installed.
  const fs::path first = tmp.path() / "first", prefix = tmp.path() / "moved" / "prefix";
  std::string out;
  ASSERT_EQ(run("cmake --install " + q(build) + " --prefix " + q(first) + " 2>&1", &out), 0) << out;
  fs::create_directories(prefix.parent_path());
  fs::rename(first, prefix);
  const fs::path share = prefix / "share" / "gustguard";
  for (const char* exe : {"gustguard-sim", "gustguard-plant", "gustguard-indi", "gustguard-nmpc",
                          "gustguard-bound", "gustguard-logger", "gustguard-top"}) {
    EXPECT_EQ(access((prefix / "bin" / exe).c_str(), X_OK), 0) << exe;
  }
  for (const char* f : {"launch.sh", "launch/processes.sh", "launch/outputs.sh",
                        "params/paper.yaml", "scenarios/indi_robust_nmpc_online_g4.yaml",
                        "qos/loopback.xml", "reference/zhang_wang_2024.yaml",
                        "security/make-certs.sh", "security/secure-profile.sh", "tools/plot_run.py",
                        "tools/plot_suite.py", "experiments/latency.sh", "netem/netns-pair.sh"}) {
    EXPECT_TRUE(fs::is_regular_file(share / f)) << f;
  }
  EXPECT_EQ(access((share / "launch.sh").c_str(), X_OK), 0);
  EXPECT_EQ(access((share / "security/make-certs.sh").c_str(), X_OK), 0);

  // The reference: the build tree's in-process run.
  const fs::path ref = tmp.path() / "ref";
  ASSERT_EQ(run(std::string(kCleanEnv) + q(build / "bin/gustguard-sim") + " --scenario " +
                    q(src / "deploy/scenarios" / kHeadline) + " --out " + q(ref) + " 2>&1",
                &out),
            0)
      << out;

  // The installed prefix in a mount namespace of its own where the checkout (and a build tree
  // outside it) is an empty tmpfs: a path compiled in, or a script that reaches into deploy/,
  // finds nothing there.
  const int domain = test_domain(37);
  const fs::path run_dir = tmp.path() / "run", sim_dir = tmp.path() / "sim";
  const fs::path script = tmp.path() / "hidden.sh";
  {
    std::ofstream s(script);
    s << "set -eu\n"
      << "mount -t tmpfs -o size=1m,mode=0755 gg-hidden " << q(src) << "\n";
    if (!inside(build, src))
      s << "mount -t tmpfs -o size=1m,mode=0755 gg-hidden " << q(build) << "\n";
    s << "if [ -e " << q(src / "deploy") << " ] || [ -e " << q(build / "bin") << " ]; then\n"
      << "  echo 'hidden.sh: the checkout is still visible' >&2; exit 90\n"
      << "fi\n"
      << "cd /\n"
      << kCleanEnv << q(prefix / "bin/gustguard-sim") << " --scenario "
      << q(share / "scenarios" / kHeadline) << " --out " << q(sim_dir) << "\n"
      << kCleanEnv << q(share / "launch.sh") << " --scenario " << q(share / "scenarios" / kHeadline)
      << " --out " << q(run_dir) << " --clock lockstep --domain " << domain << "\n";
  }
  const int rc = run("unshare --mount --propagation private bash " + q(script) + " 2>&1", &out);
  ASSERT_EQ(rc, 0) << out;
  // The tmpfs stayed in the namespace: the checkout is still there for everyone else.
  ASSERT_TRUE(fs::exists(src / "deploy/launch.sh"));

  expect_same_trajectory(ref / "trajectory.csv", sim_dir / "trajectory.csv", "installed sim");
  expect_same_trajectory(ref / "trajectory.csv", run_dir / "trajectory.csv", "installed launch.sh");
  // The parameter set the runs used is the moved prefix's.
  const std::string params = (share / "params/paper.yaml").string();
  EXPECT_NE(read_file(sim_dir / "manifest.json").find(params), std::string::npos)
      << "the in-process run's manifest does not name " << params;
  EXPECT_NE(read_file(run_dir / "manifest.json").find(params), std::string::npos)
      << "the distributed run's manifest does not name " << params;
  const std::string bin_dir = (prefix / "bin").string();
  EXPECT_NE(read_file(run_dir / "manifest.json").find(bin_dir + "/gustguard-plant"),
            std::string::npos)
      << "launch.sh did not run the prefix's programs";
  remove_orphan_port_files(domain);
}

// Without the prefix's share/gustguard the programs say what they looked for, never falling back
// to the tree they were built from.
TEST(Install, ProgramWithoutItsDataNamesWhatItLookedFor) {
  const fs::path build = GUSTGUARD_BINARY_DIR, src = GUSTGUARD_SOURCE_DIR;
  TempDir tmp("install-nodata");
  fs::create_directories(tmp.path() / "bin");
  fs::copy_file(build / "bin/gustguard-sim", tmp.path() / "bin/gustguard-sim");
  const fs::path scenario = tmp.path() / "s.yaml";
  {
    std::ifstream in(src / "deploy/scenarios" / kHeadline);
    std::ofstream(scenario) << in.rdbuf();
  }
  std::string out;
  const int rc = run(std::string(kCleanEnv) + q(tmp.path() / "bin/gustguard-sim") + " --scenario " +
                         q(scenario) + " --out " + q(tmp.path() / "out") + " 2>&1",
                     &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("GUSTGUARD_PARAMS_DIR"), std::string::npos) << out;
  EXPECT_NE(out.find((tmp.path() / "share/gustguard/params").string()), std::string::npos) << out;
  EXPECT_EQ(out.find(src.string()), std::string::npos) << "names the source tree: " << out;

  // The override, when given, is what it uses.
  const int rc2 = run(std::string(kCleanEnv) + "GUSTGUARD_PARAMS_DIR=" + q(src / "deploy/params") +
                          " " + q(tmp.path() / "bin/gustguard-sim") + " --scenario " + q(scenario) +
                          " --out " + q(tmp.path() / "out2") + " 2>&1",
                      &out);
  EXPECT_EQ(rc2, 0) << out;
}
