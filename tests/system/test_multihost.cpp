// Several hosts, emulated by two network namespaces joined by a veth pair (198.51.100.0/24; the
// machine's own interface, 192.0.2.0/24, is in neither): the NMPC worker runs in one, the other
// four services in the other, in lockstep, with the multi-host profiles that
// deploy/qos/make-multihost.sh writes (UDP on the namespace's veth address only, no shared
// memory, no multicast). The trajectory must equal gustguard-sim's, as over loopback.
//   - LockstepAcrossNamespacesEqualsInProcess: discovery by initial peers; one launch.sh
//     in the first namespace starts the worker in the second (--netns-of, --qos-of);
//   - LockstepThroughDiscoveryServerEqualsInProcess: a Fast DDS Discovery Server in the
//     first namespace; one launch.sh per namespace, as on two real machines;
//   - SecureLockstepAcrossNamespacesKeepsARogueOut: the first with launch.sh --secure, and
//     a rogue without credentials in the worker's namespace (docs/security.md).
// Needs root and `ip netns` (GTEST_SKIP otherwise). The namespaces (netns.hpp) are named after this
// process's pid and removed, with every process left in them, whatever the outcome. No two
// namespace tests run at once (CTest RESOURCE_LOCK netns); lockstep, they run beside others.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <regex>
#include <sstream>
#include <thread>

#include "netns.hpp"
#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

std::string which(const std::string& exe) {
  std::string out;
  if (run("command -v " + exe, &out) != 0) return "";
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

struct Fixture {
  std::string skip;  // non-empty: GTEST_SKIP with this reason
  std::string ip;
};

Fixture check_prerequisites() {
  Fixture f;
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) {
      f.skip = std::string(exe) + " is not built yet";
      return f;
    }
  }
  f.skip = netns_unavailable();
  if (f.skip.empty()) f.ip = which("ip");
  return f;
}

std::string make_profile(const fs::path& file, const std::string& args) {
  std::string out;
  const int rc =
      run(source_path("deploy/qos/make-multihost.sh") + " " + args + " > " + file.string(), &out);
  return rc == 0 ? "" : "make-multihost.sh " + args + ": " + out;
}

// The reference run and the scenario: the headline scheme (INDI-coupled robust NMPC, online
// bound), 3 s, as the loopback lockstep tests.
fs::path reference(const TempDir& tmp, const std::string& name) {
  const fs::path scenario =
      write_scenario(tmp.path(), name, "indi_robust_nmpc", 3.0, "  wbar: online\n");
  std::string out;
  EXPECT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                    " --out " + (tmp.path() / "sim").string(),
                &out),
            0)
      << out;
  return scenario;
}

double barrier_s(const fs::path& plant_log) {
  std::smatch m;
  const std::string log = read_file(plant_log);
  static const std::regex re("start barrier passed after ([0-9.]+) s");
  return std::regex_search(log, m, re) ? std::atof(m[1].str().c_str()) : -1.0;
}

// Waits for `launch` while sampling the namespaces' multicast memberships; returns its exit code.
int wait_watching_multicast(Child& launch, const NetnsPair& net, std::string* groups) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  int rc = -1;
  while (rc < 0 && std::chrono::steady_clock::now() < end) {
    for (const auto& ns : {net.a(), net.b()}) {
      const std::string g = NetnsPair::multicast_groups(ns);
      if (!g.empty() && groups->find(g) == std::string::npos) *groups += ns + ": " + g;
    }
    rc = launch.wait(0.5);
  }
  return rc;
}

void report(const std::string& what, const fs::path& dds, const NetnsPair& net) {
  const auto summary = read_json(dds / "summary.json");
  const double wall = summary.is_null() ? -1.0 : summary["distributed"]["run_wall_s"].get<double>();
  std::printf("[ %s ] run_wall_s %.3f, start barrier %.3f s, veth a tx %lld / rx %lld bytes\n",
              what.c_str(), wall, barrier_s(dds / "logs" / "plant.log"), net.tx_bytes_a(),
              net.rx_bytes_a());
}

}  // namespace

// Initial peers: one launcher in namespace a (plant, indi, bound, logger), the worker in b.
TEST(MultiHost, LockstepAcrossNamespacesEqualsInProcess) {
  const Fixture f = check_prerequisites();
  if (!f.skip.empty()) GTEST_SKIP() << f.skip;
  TempDir tmp("multihost-peers");
  const fs::path scenario = reference(tmp, "multihost");
  const auto shm_before = shm_files();
  NetnsPair net("p");
  if (!net.unavailable().empty()) GTEST_SKIP() << net.unavailable();
  ASSERT_TRUE(net.error().empty()) << net.error();
  const fs::path xa = tmp.path() / "host-a.xml", xb = tmp.path() / "host-b.xml";
  ASSERT_EQ(make_profile(xa, std::string("--self ") + kAddrA + " --peer " + kAddrB), "");
  ASSERT_EQ(make_profile(xb, std::string("--self ") + kAddrB + " --peer " + kAddrA), "");
  const int domain = test_domain(12);
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", xa.c_str(), 1);
  const fs::path dds = tmp.path() / "dds";
  std::string groups;
  int rc;
  {
    Child launch({f.ip, "netns", "exec", net.a(), "/bin/bash", source_path("deploy/launch.sh"),
                  "--scenario", scenario.string(), "--out", dds.string(), "--domain",
                  std::to_string(domain), "--bin", std::string(GUSTGUARD_BINARY_DIR) + "/bin",
                  "--qos-of", "nmpc=" + xb.string(), "--netns-of", "nmpc=" + net.b()},
                 tmp.path() / "launch.log");
    rc = wait_watching_multicast(launch, net, &groups);
  }
  ASSERT_EQ(rc, 0) << read_file(tmp.path() / "launch.log");
  EXPECT_TRUE(groups.empty()) << "multicast groups joined: " << groups;
  const auto manifest = read_json(dds / "manifest.json");
  const std::string nmpc_cmd = manifest["services"]["nmpc"]["command_line"].get<std::string>();
  EXPECT_NE(nmpc_cmd.find("netns exec " + net.b()), std::string::npos) << nmpc_cmd;
  EXPECT_EQ(manifest["services"]["nmpc"]["qos_profiles"].get<std::string>(), xb.string());
  EXPECT_EQ(manifest["services"]["plant"]["qos_profiles"].get<std::string>(), xa.string());
  EXPECT_GT(net.tx_bytes_a(), 0);
  EXPECT_GT(net.rx_bytes_a(), 0);
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv", dds / "trajectory.csv",
                         "initial peers");
  report("initial peers", dds, net);
  EXPECT_TRUE(orphan_shm_files(domain, &shm_before).empty());
  remove_orphan_port_files(domain);
}

// Discovery Server in namespace a; one launcher per namespace, as on two machines.
TEST(MultiHost, LockstepThroughDiscoveryServerEqualsInProcess) {
  const Fixture f = check_prerequisites();
  if (!f.skip.empty()) GTEST_SKIP() << f.skip;
  const std::string server_exe = which("fast-discovery-server");
  if (server_exe.empty()) GTEST_SKIP() << "fast-discovery-server (Debian: fastdds-tools) missing";
  TempDir tmp("multihost-ds");
  const fs::path scenario = reference(tmp, "multihost-ds");
  const auto shm_before = shm_files();
  NetnsPair net("d");
  if (!net.unavailable().empty()) GTEST_SKIP() << net.unavailable();
  ASSERT_TRUE(net.error().empty()) << net.error();
  const fs::path xs = tmp.path() / "server.xml", xa = tmp.path() / "host-a.xml",
                 xb = tmp.path() / "host-b.xml";
  const std::string server = std::string(kAddrA) + ":11811";
  ASSERT_EQ(make_profile(xs, std::string("--self ") + kAddrA + " --as-server"), "");
  ASSERT_EQ(make_profile(xa, std::string("--self ") + kAddrA + " --server " + server), "");
  ASSERT_EQ(make_profile(xb, std::string("--self ") + kAddrB + " --server " + server), "");
  const int domain = test_domain(13);
  const fs::path dds = tmp.path() / "dds", dds_b = tmp.path() / "dds-b";
  std::string groups;
  int rc_a, rc_b, rc_server;
  {
    Child ds({f.ip, "netns", "exec", net.a(), server_exe, "-i", "0", "-l", kAddrA, "-p", "11811",
              "-x", xs.string()},
             tmp.path() / "server.log");
    auto launcher = [&](const std::string& ns, const fs::path& xml, const fs::path& out,
                        const std::string& services, const std::string& log) {
      setenv("FASTRTPS_DEFAULT_PROFILES_FILE", xml.c_str(), 1);
      return std::make_unique<Child>(
          std::vector<std::string>{
              f.ip, "netns", "exec", ns, "/bin/bash", source_path("deploy/launch.sh"), "--scenario",
              scenario.string(), "--out", out.string(), "--domain", std::to_string(domain), "--bin",
              std::string(GUSTGUARD_BINARY_DIR) + "/bin", "--services", services},
          tmp.path() / log);
    };
    // One run key for both launchers, as on two machines (docs/architecture.md, "Several hosts").
    setenv("GUSTGUARD_RUN_KEY", fresh_run_key().c_str(), 1);
    auto b = launcher(net.b(), xb, dds_b, "nmpc", "launch-b.log");
    auto a = launcher(net.a(), xa, dds, "logger,bound,indi,plant", "launch-a.log");
    unsetenv("GUSTGUARD_RUN_KEY");
    rc_a = wait_watching_multicast(*a, net, &groups);
    rc_b = b->wait(30.0);
    ds.signal(SIGINT);  // the server's clean stop (SIGTERM kills it: exit 143)
    rc_server = ds.wait(5.0);
  }
  ASSERT_EQ(rc_a, 0) << read_file(tmp.path() / "launch-a.log");
  ASSERT_EQ(rc_b, 0) << read_file(tmp.path() / "launch-b.log");
  EXPECT_EQ(rc_server, 0) << read_file(tmp.path() / "server.log");
  EXPECT_TRUE(groups.empty()) << "multicast groups joined: " << groups;
  EXPECT_GT(net.tx_bytes_a(), 0);
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv", dds / "trajectory.csv",
                         "discovery server");
  report("discovery server", dds, net);
  EXPECT_TRUE(orphan_shm_files(domain, &shm_before).empty());
  remove_orphan_port_files(domain);
}

// DDS Security across namespaces: launch.sh --secure makes each service's secure profile on top
// of the multi-host one it is given (--qos-of for the worker), and a rogue without credentials in
// the worker's namespace, whose profile reaches the others over the veth, never matches a service.
TEST(MultiHost, SecureLockstepAcrossNamespacesKeepsARogueOut) {
  const Fixture f = check_prerequisites();
  if (!f.skip.empty()) GTEST_SKIP() << f.skip;
  if (!have("gustguard-rogue")) GTEST_SKIP() << "gustguard-rogue is not built yet";
  TempDir tmp("multihost-secure");
  const fs::path scenario = reference(tmp, "multihost-secure");
  std::string out;
  ASSERT_EQ(
      run(source_path("deploy/security/make-certs.sh") + " " + (tmp.path() / "certs").string(),
          &out),
      0)
      << out;
  NetnsPair net("s");
  if (!net.unavailable().empty()) GTEST_SKIP() << net.unavailable();
  ASSERT_TRUE(net.error().empty()) << net.error();
  const fs::path xa = tmp.path() / "host-a.xml", xb = tmp.path() / "host-b.xml";
  ASSERT_EQ(make_profile(xa, std::string("--self ") + kAddrA + " --peer " + kAddrB), "");
  ASSERT_EQ(make_profile(xb, std::string("--self ") + kAddrB + " --peer " + kAddrA), "");
  const int domain = test_domain(27);
  const fs::path dds = tmp.path() / "dds", rogue_report = tmp.path() / "rogue.json";
  int rc, rogue_rc;
  {
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", xa.c_str(), 1);
    Child launch({f.ip,         "netns",
                  "exec",       net.a(),
                  "/bin/bash",  source_path("deploy/launch.sh"),
                  "--scenario", scenario.string(),
                  "--out",      dds.string(),
                  "--domain",   std::to_string(domain),
                  "--bin",      std::string(GUSTGUARD_BINARY_DIR) + "/bin",
                  "--qos-of",   "nmpc=" + xb.string(),
                  "--netns-of", "nmpc=" + net.b(),
                  "--certs",    (tmp.path() / "certs").string()},
                 tmp.path() / "launch.log");
    // The rogue joins once the first service is started (a line in services.txt).
    const fs::path started = dds / "services.txt";
    for (int i = 0;
         i < 1200 && !(fs::exists(started) && fs::file_size(started) > 0) && launch.wait(0.0) < 0;
         ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", xb.c_str(), 1);
    // Armed by the timer: the secure run lets it read nothing, and a 3 s lockstep run may be
    // over in 1 s.
    Child rogue({f.ip, "netns", "exec", net.b(), bin("gustguard-rogue"), "--domain",
                 std::to_string(domain), "--attack", "command,status,plan,bound", "--arm-after",
                 "0.5", "--until-end", "--report", rogue_report.string()},
                tmp.path() / "rogue.log");
    rc = launch.wait(300.0);
    rogue.signal(SIGTERM);
    rogue_rc = rogue.wait(20.0);
  }
  ASSERT_EQ(rc, 0) << read_file(tmp.path() / "launch.log");
  EXPECT_EQ(rogue_rc, 0) << read_file(tmp.path() / "rogue.log");
  const auto manifest = read_json(dds / "manifest.json");
  EXPECT_EQ(manifest["services"]["nmpc"]["qos_profiles"].get<std::string>(),
            (dds / "security" / "profiles" / "nmpc.xml").string());
  EXPECT_NE(read_file(dds / "security" / "profiles" / "nmpc.xml").find(kAddrB), std::string::npos)
      << "the worker's secure profile is not made from host-b.xml";
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv", dds / "trajectory.csv",
                         "secure, initial peers");
  const auto r = read_json(rogue_report);
  ASSERT_TRUE(r.is_object()) << read_file(tmp.path() / "rogue.log");
  EXPECT_TRUE(r["armed"].get<bool>());
  EXPECT_EQ(r["states_seen"].get<long long>(), 0);
  for (const auto& [topic, w] : r["writers"].items())
    EXPECT_EQ(w["matched_max"].get<int>(), 0) << topic << ": " << w.dump();
  report("secure, initial peers", dds, net);
  remove_orphan_port_files(domain);
}
