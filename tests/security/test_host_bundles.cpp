// One bundle of credentials per host (make-certs.sh --host, docs/security.md "Several hosts"): a
// host holds the CA certificates, the signed governance and the identities of its own services
// only. launch.sh --certs runs on such a bundle and checks only what it starts; a bundle holding
// only the worker's key lets its holder publish no state and no command.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <set>
#include <string>
#include <thread>
#include <vector>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

std::set<std::string> files_under(const fs::path& dir) {
  std::set<std::string> f;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) f.insert(fs::relative(e.path(), dir).string());
  return f;
}

bool built() {
  for (const char* exe : {"gustguard-sim", "gustguard-plant", "gustguard-indi", "gustguard-nmpc",
                          "gustguard-bound", "gustguard-logger", "gustguard-rogue"})
    if (!have(exe)) return false;
  return true;
}

}  // namespace

// The bundles hold what their hosts run and nothing else: no CA key, no other service's key.
TEST(HostBundle, HoldsItsHostsServicesOnly) {
  TempDir tmp("bundle-files");
  const fs::path certs = tmp.path() / "certs";
  std::string out;
  ASSERT_EQ(run(source_path("deploy/security/make-certs.sh") + " --out " + certs.string() +
                    " --host a=plant,indi,bound,logger --host b=nmpc 2>&1",
                &out),
            0)
      << out;
  const std::set<std::string> common = {"identity_ca.pem", "permissions_ca.pem", "governance.p7s",
                                        "bundle.txt"};
  std::set<std::string> want_b = common;
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"})
    want_b.insert(std::string("nmpc/") + f);
  EXPECT_EQ(files_under(certs / "hosts/b"), want_b);
  std::set<std::string> want_a = common;
  for (const char* s : {"plant", "indi", "bound", "logger"})
    for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"})
      want_a.insert(std::string(s) + "/" + f);
  EXPECT_EQ(files_under(certs / "hosts/a"), want_a);
  // Each checks on its own for its services, and not for another host's.
  const std::string check = source_path("deploy/security/make-certs.sh") + " --check ";
  EXPECT_EQ(run(check + (certs / "hosts/b").string() + " 2>&1", &out), 0) << out;
  EXPECT_EQ(run(check + (certs / "hosts/b").string() + " --services nmpc 2>&1", &out), 0) << out;
  EXPECT_EQ(run(check + (certs / "hosts/b").string() + " --services nmpc,plant 2>&1", &out), 1)
      << out;
  EXPECT_NE(out.find("no identity of 'plant'"), std::string::npos) << out;
  EXPECT_EQ(run(check + (certs / "hosts/a").string() + " 2>&1", &out), 0) << out;
  // A bundle's private key is readable by its owner only.
  const auto perms = fs::status(certs / "hosts/b/nmpc/key.pem").permissions();
  EXPECT_EQ(perms & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
}

// A lockstep run on a bundle of the five services (no standby, monitor or rogue identity in it),
// and beside it a participant holding only the worker's bundle that tries to publish states and
// commands: access control refuses both writers, the run is the clean one. launch.sh on the
// worker's bundle refuses to start the plant.
TEST(HostBundle, WorkerKeyAloneCannotPublishStatesOrCommands) {
  if (!built()) GTEST_SKIP() << "services or gustguard-rogue not built";
  TempDir tmp("bundle-run");
  const fs::path certs = tmp.path() / "certs";
  std::string out;
  ASSERT_EQ(run(source_path("deploy/security/make-certs.sh") + " --out " + certs.string() +
                    " --host a=plant,indi,nmpc,bound,logger --host w=nmpc 2>&1",
                &out),
            0)
      << out;
  const fs::path scenario =
      write_scenario(tmp.path(), "bundle", "indi_robust_nmpc", 2.0, "  wbar: online\n");
  ASSERT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                    " --out " + (tmp.path() / "sim").string() + " 2>&1",
                &out),
            0)
      << out;

  // The worker's bundle runs no plant: refused before anything starts.
  const std::string launch = "/bin/bash " + source_path("deploy/launch.sh");
  const std::string bin_dir = (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string();
  EXPECT_EQ(run(launch + " --scenario " + scenario.string() + " --out " +
                    (tmp.path() / "refused").string() + " --certs " + (certs / "hosts/w").string() +
                    " --bin " + bin_dir + " 2>&1",
                &out),
            2)
      << out;
  EXPECT_NE(out.find("no identity of 'logger', 'bound', 'indi', 'plant'"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("on domain"), std::string::npos) << "a run was started:\n" << out;

  const int domain = test_domain(38);
  const std::string loopback = source_path("deploy/qos/loopback.xml");
  const fs::path rogue_xml = tmp.path() / "worker-key.xml";
  ASSERT_EQ(
      run(source_path("deploy/security/secure-profile.sh") + " " + (certs / "hosts/w").string() +
              " nmpc " + loopback + " > " + rogue_xml.string() + " 2>&1",
          &out),
      0)
      << out;
  const fs::path run_dir = tmp.path() / "run", report = tmp.path() / "rogue.json";
  int launch_rc = -1, rogue_rc = -1;
  {
    Child l({"/bin/bash", source_path("deploy/launch.sh"), "--scenario", scenario.string(), "--out",
             run_dir.string(), "--domain", std::to_string(domain), "--bin", bin_dir, "--certs",
             (certs / "hosts/a").string()},
            tmp.path() / "launch.log");
    const fs::path started = run_dir / "services.txt";
    for (int i = 0;
         i < 1200 && !(fs::exists(started) && fs::file_size(started) > 0) && l.wait(0.0) < 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", rogue_xml.c_str(), 1);
    // Armed by the first state it reads (the worker's grant lets it read states), or the timer.
    Child rogue({bin("gustguard-rogue"), "--domain", std::to_string(domain), "--attack",
                 "command,alpha", "--arm-after", "0.5", "--until-end", "--report", report.string()},
                tmp.path() / "rogue.log");
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", loopback.c_str(), 1);
    launch_rc = l.wait(240.0);
    rogue.signal(SIGTERM);
    rogue_rc = rogue.wait(20.0);
  }
  ASSERT_EQ(launch_rc, 0) << read_file(tmp.path() / "launch.log");
  EXPECT_EQ(rogue_rc, 0) << read_file(tmp.path() / "rogue.log");
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv", run_dir / "trajectory.csv",
                         "bundle a, worker's key beside it");
  const nlohmann::json r = read_json(report);
  ASSERT_TRUE(r.is_object()) << "no rogue report";
  EXPECT_TRUE(r["armed"].get<bool>()) << r.dump(2);
  for (const char* topic : {"gustguard/state", "gustguard/command"}) {
    ASSERT_TRUE(r["writers"].contains(topic)) << topic << " not attempted: " << r.dump(2);
    const auto& w = r["writers"][topic];
    EXPECT_FALSE(w["created"].get<bool>()) << topic << " writer was allowed: " << w.dump();
    EXPECT_EQ(w["matched_max"].get<int>(), 0) << topic << ": " << w.dump();
  }
  // Its grant is the worker's: it reads the run, so the refusal is of its writes, not of it.
  EXPECT_GT(r["states_seen"].get<long long>(), 0) << r.dump(2);
  remove_orphan_port_files(domain);
}
