// Two hosts as a user makes them (docs/architecture.md, "Several hosts"), through the script the
// docs give, deploy/experiments/two-hosts.sh: two network namespaces joined by a veth with a 2 ms
// one-way delay; each host's programs and launcher unpacked from the package (dpkg-deb -x of the
// .deb that the fixture system.TwoHosts.Package builds); the checkout, the CAs and the other
// host's files hidden from each host by a mount namespace; one launch.sh per host, the run file
// copied from A to B.
//   - SecureLockstepFromThePackageEqualsInProcess: --secure, each host holding its own bundle of
//     keys only, discovery by initial peers; the trajectory equals the build tree's gustguard-sim
//     run to the bit;
//   - WorkerKilledMidGustIsRestartedByItsLauncher: realtime through the Discovery Server A's
//     launcher starts, B's clock 5 ms behind A's; B's worker SIGKILLed 0.25 s into the gust, B's
//     launcher restarts it, the LCO is still removed; the worker measured the offset and kept
//     the plans' publish phase; A's summary.json gives that offset and the hops between A and B
//     corrected by it.
// Needs root (namespaces, mounts): skipped otherwise, saying so. The realtime case runs alone
// (RUN_SERIAL).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <string>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

// Quoted for the shell (mkdtemp's and the checkout's paths: no quote in them).
std::string q(const fs::path& p) {
  std::string s = p.string();
  s.insert(s.begin(), '\'');
  s.push_back('\'');
  return s;
}

// The fixture's package (tests/install/CMakeLists.txt: system.TwoHosts.Package).
fs::path package() {
  const fs::path dir = fs::path(GUSTGUARD_BINARY_DIR) / "tests" / "two-hosts-package";
  if (!fs::is_directory(dir)) return {};
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".deb") return e.path();
  return {};
}

std::string skip_reason() {
  if (geteuid() != 0) return "needs root (ip netns, unshare -m, mount --bind): run as root";
  if (run("command -v ip > /dev/null && command -v dpkg-deb > /dev/null") != 0)
    return "ip (iproute2) or dpkg-deb is missing";
  if (package().empty())
    return "no package in build/tests/two-hosts-package (its fixture system.TwoHosts.Package did "
           "not run)";
  return "";
}

// two-hosts.sh with `args`; its output in `log`.
int two_hosts(const TempDir& tmp, const std::string& args, std::string* log) {
  return run(q(source_path("deploy/experiments/two-hosts.sh")) + " --deb " + q(package()) +
                 " --out " + q(tmp.path() / "2h") + " " + args + " 2>&1",
             log);
}

// The private keys under `dir`, relative to it.
std::vector<std::string> keys_under(const fs::path& dir) {
  std::vector<std::string> keys;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename() == "key.pem") keys.push_back(fs::relative(e.path(), dir).string());
  return keys;
}

}  // namespace

TEST(TwoHosts, SecureLockstepFromThePackageEqualsInProcess) {
  const std::string skip = skip_reason();
  if (!skip.empty()) GTEST_SKIP() << skip;
  TempDir tmp("two-hosts-lockstep");
  const fs::path scenario =
      write_scenario(tmp.path(), "two-hosts", "indi_robust_nmpc", 2.0, "  wbar: online\n");
  std::string out;
  ASSERT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + q(scenario) + " --out " +
                    q(tmp.path() / "sim") + " 2>&1",
                &out),
            0)
      << out;
  const int domain = test_domain(32);
  const int rc = two_hosts(
      tmp, "--scenario " + q(scenario) + " --secure --domain " + std::to_string(domain), &out);
  ASSERT_EQ(rc, 0) << out;
  const fs::path d = tmp.path() / "2h";
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv",
                         d / "host-a" / "run" / "trajectory.csv", "two hosts, secure lockstep");

  // Each host held its own services' keys only, and ran its own prefix's programs.
  EXPECT_EQ(keys_under(d / "host-b" / "certs"), std::vector<std::string>{"nmpc/key.pem"});
  auto a_keys = keys_under(d / "host-a" / "certs");
  std::sort(a_keys.begin(), a_keys.end());
  EXPECT_EQ(a_keys, (std::vector<std::string>{"bound/key.pem", "indi/key.pem", "logger/key.pem",
                                              "plant/key.pem"}));
  const auto ma = read_json(d / "host-a" / "run" / "manifest.json");
  const auto mb = read_json(d / "host-b" / "run" / "manifest.json");
  const std::string bin_a = (d / "host-a" / "root" / "usr" / "bin").string();
  const std::string bin_b = (d / "host-b" / "root" / "usr" / "bin").string();
  EXPECT_NE(ma["services"]["plant"]["command_line"].get<std::string>().find(bin_a + "/"),
            std::string::npos)
      << ma["services"]["plant"].dump(2);
  EXPECT_NE(mb["services"]["nmpc"]["command_line"].get<std::string>().find(bin_b + "/"),
            std::string::npos)
      << mb["services"]["nmpc"].dump(2);
  // Secure: initial peers, carried by the run file; the host profile is UDP on its own address.
  EXPECT_NE(read_file(d / "host-b" / "run.env").find("discovery=peers:198.51.100.1,198.51.100.2"),
            std::string::npos);
  EXPECT_NE(read_file(d / "host-b" / "run" / "qos" / "host.xml").find("198.51.100.2"),
            std::string::npos);
  EXPECT_EQ(read_file(d / "host-b" / "run" / "qos" / "host.xml").find("SHM"), std::string::npos);
  // The worker's plans reached A (200 ticks, a solve at each).
  const auto summary = read_json(d / "host-a" / "run" / "summary.json");
  EXPECT_GT(summary["distributed"]["services"]["nmpc"]["status"]["solves"].get<long>(), 150)
      << summary["distributed"]["services"]["nmpc"].dump(2);
  // Lockstep: no clock is compared, none measured, the hops are as the stamps give them.
  const auto& co = summary["distributed"]["clock_offset"];
  EXPECT_EQ(co["exchanges"], 0) << co.dump(2);
  EXPECT_TRUE(co["hops_corrected"].empty()) << co.dump(2);
  EXPECT_FALSE(summary["latency_ms"]["state_to_plan"].contains("uncorrected"))
      << summary["latency_ms"].dump(2);
  remove_orphan_port_files(domain);
}

TEST(TwoHosts, WorkerKilledMidGustIsRestartedByItsLauncher) {
  const std::string skip = skip_reason();
  if (!skip.empty()) GTEST_SKIP() << skip;
  TempDir tmp("two-hosts-kill");
  const fs::path scenario =
      write_scenario(tmp.path(), "two-hosts-kill", "indi_robust_nmpc", 4.0, "  wbar: online\n");
  const int domain = test_domain(33);
  std::string out;
  const int rc = two_hosts(tmp,
                           "--scenario " + q(scenario) +
                               " --clock realtime --kill-worker-at 0.25 --clock-offset-ms -5" +
                               " --domain " + std::to_string(domain),
                           &out);
  ASSERT_EQ(rc, 0) << out;
  const fs::path d = tmp.path() / "2h";
  const auto report = read_json(d / "two-hosts.json");
  ASSERT_FALSE(report["worker_killed_utc"].is_null()) << report.dump(2) << out;
  EXPECT_EQ(report["exit_a"], 0) << out;
  EXPECT_EQ(report["exit_b"], 3) << "B's launcher records the death: " << out;

  // B's launcher saw the death and restarted its worker; A's record shows the restarted one.
  const auto sup = read_json(d / "host-b" / "run" / "supervision.json");
  EXPECT_EQ(sup["services"]["nmpc"]["deaths"], 1) << sup.dump(2);
  EXPECT_EQ(sup["services"]["nmpc"]["starts"], 2) << sup.dump(2);
  EXPECT_TRUE(sup["lost"].empty()) << sup.dump(2);
  const auto summary = read_json(d / "host-a" / "run" / "summary.json");
  const auto& nmpc = summary["distributed"]["services"]["nmpc"];
  const auto mb = read_json(d / "host-b" / "run" / "manifest.json");
  EXPECT_EQ(nmpc["pid"], mb["services"]["nmpc"]["pid"]) << nmpc.dump(2) << mb.dump(2);
  EXPECT_GT(nmpc["status"]["solves"].get<long>(), 0) << nmpc.dump(2);
  // The LCO is removed all the same (open loop: about 4 deg).
  EXPECT_LT(summary["lco_pitch_amplitude_deg"].get<double>(), 0.5) << summary.dump(2);

  // B's clock 5 ms behind A's: the worker measures it over DDS, within its uncertainty (half the
  // round trip, 2 ms each way: about 2.2 ms; the link is symmetric, so much closer), and holds
  // each plan to the phase on A's clock. Uncorrected, every plan would leave 7 ms after its solve
  // and reach indi after the tick it is for: plan_age 1 at nearly every sample. In the last
  // second (the restarted worker's), most samples are from the plan of their own tick.
  const auto& m = report["worker_measured_clock_offset"];
  ASSERT_TRUE(m.is_object()) << report.dump(2);
  EXPECT_NEAR(m["offset_ms"].get<double>(), -5.0, 0.5) << m.dump();
  EXPECT_LT(m["uncertainty_ms"].get<double>(), 3.0) << m.dump();
  EXPECT_GT(m["exchanges"].get<long>(), 100) << m.dump();
  const Csv tr = read_csv(d / "host-a" / "run" / "trajectory.csv");
  const auto t = tr.column("t"), age = tr.column("plan_age");
  long last_second = 0, own_tick = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 3.0) continue;
    ++last_second;
    if (age[i] == 0.0) ++own_tick;
  }
  EXPECT_GT(own_tick, last_second * 8 / 10) << own_tick << " of " << last_second;

  // A's summary.json carries the worker's measurement (its status: the restarted worker's), and
  // the hops between A and B on A's clock by it, the uncorrected figures beside. Uncorrected,
  // state_to_plan reads 5 ms short (B's plan stamps are 5 ms early) and plan_to_command 5 ms
  // long. On A's clock a plan leaves the worker at the publish phase, 7 ms after its state, or
  // when its solve ends (7.07 ms median in runs without an offset); a command comes after its
  // plan crossed the 2 ms link.
  const auto& co = summary["distributed"]["clock_offset"];
  ASSERT_TRUE(co.contains("offset_ms")) << co.dump(2);
  EXPECT_NEAR(co["offset_ms"].get<double>(), -5.0,
              std::max(0.5, co["uncertainty_ms"].get<double>()))
      << co.dump(2);
  EXPECT_EQ(co["measured_by"], "nmpc") << co.dump(2);
  EXPECT_GT(co["exchanges"].get<long>(), 100) << co.dump(2);
  EXPECT_EQ(co["offset_ms"], nmpc["status"]["clock_offset_ms"]) << nmpc.dump(2);
  const auto& sp = summary["latency_ms"]["state_to_plan"];
  const auto& pc = summary["latency_ms"]["plan_to_command"];
  ASSERT_TRUE(sp.contains("uncorrected")) << summary["latency_ms"].dump(2);
  ASSERT_TRUE(pc.contains("uncorrected")) << summary["latency_ms"].dump(2);
  EXPECT_NEAR(sp["median"].get<double>() - sp["uncorrected"]["median"].get<double>(), 5.0, 0.5)
      << sp.dump(2);
  EXPECT_DOUBLE_EQ(sp["clock_correction_ms"].get<double>(), -co["offset_ms"].get<double>());
  EXPECT_DOUBLE_EQ(pc["clock_correction_ms"].get<double>(), co["offset_ms"].get<double>());
  EXPECT_GT(sp["median"].get<double>(), 6.5) << sp.dump(2);
  EXPECT_LT(sp["median"].get<double>(), 15.0) << sp.dump(2);
  EXPECT_GT(pc["median"].get<double>(), 1.5) << pc.dump(2);
  EXPECT_GT(pc["uncorrected"]["median"].get<double>() - pc["median"].get<double>(), 4.5)
      << pc.dump(2);

  // Discovery went through the server A's launcher started, named in the run file.
  EXPECT_NE(read_file(d / "host-b" / "run.env").find("discovery=server:198.51.100.1:11811"),
            std::string::npos);
  EXPECT_NE(read_file(d / "host-a" / "run" / "services.txt").find("discovery-server "),
            std::string::npos);
  EXPECT_NE(read_file(d / "host-a" / "run" / "logs" / "discovery-server.log")
                .find("UDPv4:[198.51.100.1]:11811"),
            std::string::npos);
  remove_orphan_port_files(domain);
}
