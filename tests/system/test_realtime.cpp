// Realtime on loopback: a 5 s run completes, the LCO is gone, and the deadline and fallback
// counters are reported (their values are benchmark figures, not assertions). RUN_SERIAL.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <cmath>
#include <utility>
#include <vector>

#include "system_helpers.hpp"

using namespace gg_system;

namespace {
// deploy/launch.sh on `domain` with this build's services (options and --out to be added).
std::string launch_cmd(const fs::path& scenario, int domain) {
  return source_path("deploy/launch.sh") + " --scenario " + scenario.string() + " --domain " +
         std::to_string(domain) + " --bin " + GUSTGUARD_BINARY_DIR + "/bin";
}

// deploy/launch.sh --clock realtime on the test's domain slot.
int launch_realtime(const fs::path& scenario, const fs::path& out_dir, int slot, std::string* out) {
  return run(
      launch_cmd(scenario, test_domain(slot)) + " --clock realtime --out " + out_dir.string(), out);
}

// The CPUs this test may run on (and so launch.sh, which it starts).
std::vector<int> allowed_cpus() {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  std::vector<int> v;
  if (sched_getaffinity(0, sizeof cpus, &cpus) != 0) return v;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &cpus)) v.push_back(c);
  }
  return v;
}
}  // namespace

TEST(Realtime, FiveSecondRunRemovesLcoAndReportsCounters) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("realtime");
  const fs::path scenario =
      write_scenario(tmp.path(), "realtime", "indi_robust_nmpc", 5.0, "  wbar: online\n");
  std::string out;
  const int rc = launch_realtime(scenario, tmp.path() / "dds", 10, &out);
  ASSERT_EQ(rc, 0) << out;
  const auto s = read_json(tmp.path() / "dds" / "summary.json");
  ASSERT_FALSE(s.is_null());
  // Open loop, this gust leaves an LCO of about 4.8 deg; closed loop it decays away.
  EXPECT_LT(s["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s.dump(2);
  const auto& svc = s["distributed"]["services"];
  for (const char* name : {"plant", "indi", "nmpc", "bound"}) {
    ASSERT_TRUE(svc.contains(name)) << name;
    EXPECT_TRUE(svc[name].contains("deadline_misses")) << name;
    EXPECT_TRUE(svc[name].contains("fallbacks")) << name;
  }
  EXPECT_EQ(s["distributed"]["samples"]["state"].get<long>(), 5001);
  // launch.sh puts the worker on SCHED_FIFO 50, below plant, indi and bound (80, 70, 60); the
  // service logs the policy it got, or that it was refused (no CAP_SYS_NICE).
  for (const auto& [svc_name, prio] :
       {std::pair<const char*, int>{"plant", 80}, {"indi", 70}, {"bound", 60}, {"nmpc", 50}}) {
    const std::string log =
        read_file(tmp.path() / "dds" / "logs" / (std::string(svc_name) + ".log"));
    const std::string p = std::to_string(prio);
    EXPECT_TRUE(log.find("SCHED_FIFO priority " + p) != std::string::npos ||
                log.find("SCHED_FIFO " + p + " refused") != std::string::npos)
        << svc_name << ":\n"
        << log;
  }
  // ... and pins them when it may use two CPUs (the test below checks where).
  const auto m = read_json(tmp.path() / "dds" / "manifest.json");
  EXPECT_EQ(m["launcher"]["pinned"].get<bool>(), allowed_cpus().size() >= 2) << m.dump(2);
  std::printf(
      "realtime 5 s: LCO %.4f deg; indi deadline misses %lld, fallbacks %lld; plant "
      "deadline misses %lld, fallbacks %lld; indi hop (state->command) p99 %.3f ms\n",
      s["lco_pitch_amplitude_deg"].get<double>(), svc["indi"]["deadline_misses"].get<long long>(),
      svc["indi"]["fallbacks"].get<long long>(), svc["plant"]["deadline_misses"].get<long long>(),
      svc["plant"]["fallbacks"].get<long long>(),
      s["latency_ms"]["state_to_command"]["p99"].get<double>());
}

// The paper's "6.67 Hz" worker in realtime: a plan every 150 ms, applied over its horizon. Its
// plans must reach indi early enough that it never runs past realtime.plan_max_age_ms (a publish
// phase scaled with the plan period did exactly that, and the LCO stayed).
TEST(Realtime, PlanEvery150msRemovesLco) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("realtime-6hz");
  const fs::path scenario = write_scenario(tmp.path(), "realtime6hz", "indi_robust_nmpc", 5.0,
                                           "  wbar: online\n  nmpc_period_ticks: 15\n");
  std::string out;
  const int rc = launch_realtime(scenario, tmp.path() / "dds", 14, &out);
  ASSERT_EQ(rc, 0) << out;
  const auto s = read_json(tmp.path() / "dds" / "summary.json");
  ASSERT_FALSE(s.is_null());
  EXPECT_LT(s["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s.dump(2);
  const auto& indi = s["distributed"]["services"]["indi"]["status"];
  // Measured on a quiet machine: 1 fallback tick (the first, no plan yet) of 501. With the phase
  // bug, 47 % of the ticks fell back; a loaded machine delays some plans past the age limit.
  EXPECT_LT(indi["fallback_ticks"].get<long long>(), 100) << indi.dump(2);
  std::printf("realtime 6.67 Hz, 5 s: LCO %.4f deg, %lld fallback ticks of 501\n",
              s["lco_pitch_amplitude_deg"].get<double>(), indi["fallback_ticks"].get<long long>());
}

// A stale command at the plant (realtime, no indi at all): the plant holds the last command
// for realtime.command_hold_ms, then commands zero deflection, and counts both.
TEST(Realtime, StaleCommandIsHeldThenZeroedAndCounted) {
  TempDir tmp("stale-command");
  const int domain = test_domain(11);
  const fs::path scenario =
      write_scenario(tmp.path(), "stale", "indi_robust_nmpc", 1.0, "  wbar: online\n");
  Child logger(
      {bin("gustguard-logger"), "--scenario", scenario.string(), "--domain", std::to_string(domain),
       "--clock", "realtime", "--out", (tmp.path() / "run").string(), "--expect", "plant"},
      tmp.path() / "logger.log");
  Child plant({bin("gustguard-plant"), "--scenario", scenario.string(), "--domain",
               std::to_string(domain), "--clock", "realtime", "--expect", "logger"},
              tmp.path() / "plant.log");
  EXPECT_EQ(plant.wait(120.0), 0) << read_file(tmp.path() / "plant.log");
  EXPECT_EQ(logger.wait(120.0), 0) << read_file(tmp.path() / "logger.log");
  const auto s = read_json(tmp.path() / "run" / "summary.json");
  ASSERT_FALSE(s.is_null()) << read_file(tmp.path() / "logger.log");
  const auto& st = s["distributed"]["services"]["plant"]["status"];
  EXPECT_GT(st["command_zeroed"].get<long long>(), 0) << st.dump(2);
  EXPECT_EQ(s["distributed"]["services"]["plant"]["fallbacks"].get<long long>(),
            st["command_zeroed"].get<long long>() + st["command_held"].get<long long>());
  const std::string log = read_file(tmp.path() / "plant.log");
  EXPECT_NE(log.find("flap commanded to zero"), std::string::npos) << log;
  const auto left = orphan_shm_files(domain);
  EXPECT_TRUE(left.empty()) << left.size() << " files, first " << (left.empty() ? "" : left[0]);
  remove_orphan_port_files(domain);
}

// launch.sh --keep-awake: one busy loop per CPU for the run, recorded in the manifest, and none
// left when launch.sh returns; refused in lockstep.
TEST(Realtime, KeepAwakeLoopsLastAsLongAsTheRun) {
  TempDir tmp("keep-awake");
  const fs::path scenario = write_scenario(tmp.path(), "awake", "open_loop", 1.0);
  const int domain = test_domain(17);
  const std::string base = launch_cmd(scenario, domain) + " --services logger,plant --keep-awake";
  std::string out;
  EXPECT_EQ(run(base + " --out " + (tmp.path() / "lockstep").string(), &out), 2) << out;
  EXPECT_NE(out.find("--keep-awake is for --clock realtime"), std::string::npos) << out;

  ASSERT_EQ(run(base + " --clock realtime --out " + (tmp.path() / "dds").string(), &out), 0) << out;
  const auto m = read_json(tmp.path() / "dds" / "manifest.json");
  EXPECT_EQ(m["launcher"]["keep_awake_loops"].get<long>(), sysconf(_SC_NPROCESSORS_ONLN))
      << m.dump(2);
  EXPECT_EQ(
      read_json(tmp.path() / "dds" / "summary.json")["distributed"]["samples"]["state"].get<long>(),
      1001);
  // The loops are named gustguard-keep-awake-<domain> (their $0).
  const std::string name = "gustguard-keep-awake-" + std::to_string(domain);
  std::error_code ec;
  for (const auto& p : fs::directory_iterator("/proc", ec)) {
    const std::string cmdline = read_file(p.path() / "cmdline");
    EXPECT_EQ(cmdline.find(name), std::string::npos)
        << "a busy loop is still running: pid " << p.path().filename().string();
  }
  remove_orphan_port_files(domain);
}

// launch.sh --pin (the realtime default on two CPUs): plant, indi and bound on one CPU, the worker
// on another, as the manifest and each service's own log (its affinity, read by the service)
// say; refused in lockstep; --no-pin leaves them where the scheduler puts them.
TEST(Realtime, PinPutsTheControlLoopOnOneCpuAndTheWorkerOnAnother) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  const std::vector<int> allowed = allowed_cpus();
  if (allowed.size() < 2) GTEST_SKIP() << "--pin needs two CPUs";
  TempDir tmp("pin");
  const fs::path scenario =
      write_scenario(tmp.path(), "pin", "indi_robust_nmpc", 2.0, "  wbar: online\n");
  const int domain = test_domain(18);
  const std::string base = launch_cmd(scenario, domain) + " --pin";
  std::string out;
  EXPECT_EQ(run(base + " --out " + (tmp.path() / "lockstep").string(), &out), 2) << out;
  EXPECT_NE(out.find("--pin is for --clock realtime"), std::string::npos) << out;

  ASSERT_EQ(run(base + " --clock realtime --out " + (tmp.path() / "dds").string(), &out), 0) << out;
  const auto m = read_json(tmp.path() / "dds" / "manifest.json");
  EXPECT_TRUE(m["launcher"]["pinned"].get<bool>()) << m.dump(2);
  const std::pair<const char*, int> expected[] = {
      {"plant", allowed[0]}, {"indi", allowed[0]}, {"bound", allowed[0]}, {"nmpc", allowed[1]}};
  for (const auto& [name, cpu] : expected) {
    EXPECT_EQ(m["services"][name]["cpu"].get<int>(), cpu) << name << ": " << m.dump(2);
    const std::string log = read_file(tmp.path() / "dds" / "logs" / (std::string(name) + ".log"));
    EXPECT_NE(log.find("CPU affinity " + std::to_string(cpu) + " "), std::string::npos)
        << name << ":\n"
        << log;
  }
  EXPECT_FALSE(m["services"]["logger"].contains("cpu")) << m.dump(2);
  EXPECT_EQ(
      read_json(tmp.path() / "dds" / "summary.json")["distributed"]["samples"]["state"].get<long>(),
      2001);

  ASSERT_EQ(run(launch_cmd(scenario, domain) + " --clock realtime --no-pin --out " +
                    (tmp.path() / "free").string(),
                &out),
            0)
      << out;
  const auto free = read_json(tmp.path() / "free" / "manifest.json");
  EXPECT_FALSE(free["launcher"]["pinned"].get<bool>()) << free.dump(2);
  for (const char* name : {"plant", "indi", "bound", "nmpc", "logger"}) {
    EXPECT_FALSE(free["services"][name].contains("cpu")) << name << ": " << free.dump(2);
    // (A service logs its affinity when it is narrower than the machine's: only if this test
    // itself runs on every CPU must the free services say nothing.)
    if (static_cast<long>(allowed.size()) == sysconf(_SC_NPROCESSORS_ONLN)) {
      EXPECT_EQ(read_file(tmp.path() / "free" / "logs" / (std::string(name) + ".log"))
                    .find("CPU affinity"),
                std::string::npos)
          << name;
    }
  }
  const auto left = orphan_shm_files(domain);
  EXPECT_TRUE(left.empty()) << left.size() << " files, first " << (left.empty() ? "" : left[0]);
  remove_orphan_port_files(domain);
}
