// Supervision (tier and label `fault`): deploy/launch.sh takes a service's death as an event of
// the run. Each case is a realtime run of the headline scheme with one fault injected from here:
// a worker killed and restarted, a worker stalled, indi killed, the launcher itself killed, the
// logger killed and restarted.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kRunS = 4.0;      // [s] simulated (realtime: wall) duration
constexpr double kFaultAtS = 1.5;  // [s] after the start barrier

// One launch.sh run of the test, started in the constructor.
class LaunchRun {
 public:
  LaunchRun(const TempDir& tmp, int slot, double duration_s, const std::vector<std::string>& extra,
            const std::string& clock = "realtime")
      : out_(tmp.path() / "run"), log_(tmp.path() / "launch.log") {
    domain_ = test_domain(slot);
    const fs::path scenario =
        write_scenario(tmp.path(), "fault", "indi_robust_nmpc", duration_s, "  wbar: online\n");
    std::vector<std::string> argv = {"/bin/bash",   source_path("deploy/launch.sh"),
                                     "--scenario",  scenario.string(),
                                     "--out",       out_.string(),
                                     "--domain",    std::to_string(domain_),
                                     "--bin",       std::string(GUSTGUARD_BINARY_DIR) + "/bin",
                                     "--clock",     clock,
                                     "--log-level", "info"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    launch_ = std::make_unique<Child>(argv, log_);
  }
  ~LaunchRun() {
    launch_.reset();
    // Whatever a failed case left: no process of the run survives it.
    for (const auto& [name, p] : all_pids()) kill(p, SIGKILL);
    remove_orphan_port_files(domain_);
  }

  // Waits until the plant has passed its start barrier and then `after_s` more; false on timeout.
  bool wait_running(double after_s) {
    for (int i = 0; i < 600; ++i) {
      if (read_file(out_ / "logs" / "plant.log").find("start barrier passed") !=
          std::string::npos) {
        std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  // The newest pid of each service (services.txt: "name pid command...", a line per start).
  std::map<std::string, pid_t> pids() const {
    std::map<std::string, pid_t> m;
    for (const auto& [name, p] : all_pids()) m[name] = p;
    return m;
  }
  std::vector<std::pair<std::string, pid_t>> all_pids() const {
    std::vector<std::pair<std::string, pid_t>> v;
    std::istringstream in(read_file(out_ / "services.txt"));
    std::string name, rest;
    pid_t p;
    while (in >> name >> p && std::getline(in, rest)) v.emplace_back(name, p);
    return v;
  }

  int wait(double timeout_s) { return launch_->wait(timeout_s); }
  Child& launcher() { return *launch_; }
  std::string log() const { return read_file(log_); }
  const fs::path& out() const { return out_; }

 private:
  fs::path out_;
  fs::path log_;
  int domain_ = -1;
  std::unique_ptr<Child> launch_;
};

const nlohmann::json* event(const nlohmann::json& sup, const std::string& svc,
                            const std::string& what) {
  for (const auto& e : sup["events"]) {
    if (e["service"] == svc && e["event"] == what) return &e;
  }
  return nullptr;
}

// A process that runs (a zombie no longer does).
bool alive(pid_t p) {
  if (kill(p, 0) != 0) return false;
  const std::string stat = read_file("/proc/" + std::to_string(p) + "/stat");
  const size_t close = stat.rfind(')');
  return close == std::string::npos || close + 2 >= stat.size() || stat[close + 2] != 'Z';
}

double column_max(const Csv& c, const std::string& name, double t0, double t1) {
  const auto t = c.column("t");
  const auto v = c.column(name);
  double m = -1e300;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= t0 && t[i] <= t1) m = std::max(m, v[i]);
  }
  return m;
}

}  // namespace

TEST(Supervision, WorkerKilledMidGustIsRestarted) {
  TempDir tmp("sup-kill");
  LaunchRun lr(tmp, 19, kRunS, {"--restart", "nmpc"});
  ASSERT_TRUE(lr.wait_running(kFaultAtS)) << lr.log();
  const pid_t worker = lr.pids().at("nmpc");
  ASSERT_EQ(kill(worker, SIGKILL), 0);
  const int rc = lr.wait(120.0);
  const std::string log = lr.log();
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("LOST: nmpc died 1 time(s) during the run, restarted 1 time(s)"),
            std::string::npos)
      << log;

  const auto sup = read_json(lr.out() / "supervision.json");
  const auto* died = event(sup, "nmpc", "died");
  const auto* restarted = event(sup, "nmpc", "restarted");
  ASSERT_NE(died, nullptr) << sup.dump(2);
  ASSERT_NE(restarted, nullptr) << sup.dump(2);
  EXPECT_EQ((*died)["exit_code"], 137) << sup.dump(2);
  // The delay is a lower bound; the launcher looks every 100 ms.
  const double delay = (*restarted)["t_s"].get<double>() - (*died)["t_s"].get<double>();
  EXPECT_GE(delay, 0.5) << sup.dump(2);
  EXPECT_LT(delay, 1.5) << sup.dump(2);
  EXPECT_TRUE(sup["lost"].empty()) << sup.dump(2);
  EXPECT_EQ(sup["services"]["nmpc"]["starts"], 2) << sup.dump(2);
  EXPECT_EQ(sup["services"]["plant"]["deaths"], 0) << sup.dump(2);
  EXPECT_EQ(lr.pids().at("nmpc") != worker, true);

  // The run went on to its end, and says what happened in its summary and manifest.
  const auto summary = read_json(lr.out() / "summary.json");
  EXPECT_EQ(summary["supervision"], sup);
  EXPECT_EQ(read_json(lr.out() / "manifest.json")["supervision"], sup);
  EXPECT_EQ(read_json(lr.out() / "manifest.json")["services"]["nmpc"]["starts"], 2);
  EXPECT_TRUE(summary["distributed"]["end_of_run_seen"].get<bool>()) << summary.dump(2);
  const Csv tr = read_csv(lr.out() / "trajectory.csv");
  ASSERT_FALSE(tr.rows.empty());
  EXPECT_NEAR(tr.column("t").back(), kRunS, 0.01);
  // Without a worker indi misses plan deadlines (at least the restart delay, 50 ticks of
  // 10 ms, over plan_deadline_periods) and falls back; the restarted worker reports, and its
  // plans drive indi again before the end.
  const auto& services = summary["distributed"]["services"];
  EXPECT_GE(services["indi"]["status"]["plan_deadline_misses"].get<long>(), 25)
      << services["indi"].dump(2);
  EXPECT_EQ(services["nmpc"]["pid"], lr.pids().at("nmpc")) << "the restarted worker's status";
  EXPECT_GT(services["nmpc"]["status"]["solves"].get<long>(), 0) << services["nmpc"].dump(2);
  EXPECT_LE(column_max(tr, "plan_age", kRunS - 0.3, kRunS), 5.0);
  EXPECT_EQ(column_max(tr, "fallback", kRunS - 0.3, kRunS), 0.0);
}

TEST(Supervision, WorkerStalledMissesAreCountedAndKept) {
  TempDir tmp("sup-stall");
  LaunchRun lr(tmp, 19, kRunS, {});
  ASSERT_TRUE(lr.wait_running(kFaultAtS)) << lr.log();
  const pid_t worker = lr.pids().at("nmpc");
  ASSERT_EQ(kill(worker, SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(worker, SIGCONT), 0);
  const int rc = lr.wait(120.0);
  EXPECT_EQ(rc, 0) << "a stall is no death:\n" << lr.log();
  const auto sup = read_json(lr.out() / "supervision.json");
  EXPECT_TRUE(sup["events"].empty()) << sup.dump(2);
  // 0.3 s without a plan: at least 20 plan deadlines of 10 ms (times plan_deadline_periods)
  // missed, and still so in the final summary (the end of the run does not close the count).
  const auto summary = read_json(lr.out() / "summary.json");
  const auto& indi = summary["distributed"]["services"]["indi"]["status"];
  EXPECT_GE(indi["plan_deadline_misses"].get<long>(), 15) << indi.dump(2);
}

TEST(Supervision, IndiKilledTheStaleCommandRuleEngages) {
  TempDir tmp("sup-indi");
  LaunchRun lr(tmp, 19, kRunS, {"--restart", "nmpc"});
  ASSERT_TRUE(lr.wait_running(kFaultAtS)) << lr.log();
  ASSERT_EQ(kill(lr.pids().at("indi"), SIGKILL), 0);
  const int rc = lr.wait(120.0);
  const std::string log = lr.log();
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("LOST: indi died 1 time(s) during the run, lost"), std::string::npos) << log;
  const auto sup = read_json(lr.out() / "supervision.json");
  EXPECT_EQ(sup["lost"], nlohmann::json::array({"indi"})) << sup.dump(2);
  ASSERT_NE(event(sup, "indi", "died"), nullptr) << sup.dump(2);
  EXPECT_EQ(event(sup, "indi", "restarted"), nullptr) << sup.dump(2);
  // The plant flew on: without commands its stale-command rule zeroes the flap (about 2.5 s of
  // 1 kHz samples, less the hold), and counts each sample.
  const auto summary = read_json(lr.out() / "summary.json");
  EXPECT_EQ(summary["supervision"]["lost"], nlohmann::json::array({"indi"}));
  const auto& plant = summary["distributed"]["services"]["plant"]["status"];
  EXPECT_GT(plant["command_zeroed"].get<long>(), 1000) << plant.dump(2);
  EXPECT_EQ(summary["distributed"]["services"]["plant"]["state"], "finished") << plant.dump(2);
  const Csv tr = read_csv(lr.out() / "trajectory.csv");
  EXPECT_NEAR(tr.column("t").back(), kRunS, 0.01);
}

TEST(Supervision, LauncherKilledNoServiceOutlivesIt) {
  TempDir tmp("sup-launcher");
  LaunchRun lr(tmp, 19, 30.0, {});
  ASSERT_TRUE(lr.wait_running(1.0)) << lr.log();
  const auto pids = lr.all_pids();
  ASSERT_EQ(pids.size(), 5u) << lr.log();
  lr.launcher().signal(SIGKILL);
  const auto t0 = Clock::now();
  std::map<std::string, double> gone_after;  // [s] after the launcher's death
  while (Clock::now() - t0 < std::chrono::seconds(10) && gone_after.size() < pids.size()) {
    for (const auto& [name, p] : pids) {
      if (!gone_after.count(name) && !alive(p)) {
        gone_after[name] = std::chrono::duration<double>(Clock::now() - t0).count();
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(lr.wait(5.0), 128 + SIGKILL);
  for (const auto& [name, p] : pids) {
    ASSERT_TRUE(gone_after.count(name)) << name << " still runs 10 s after the launcher died";
    EXPECT_LE(gone_after[name], 1.0) << name;
    std::printf("%s gone %.3f s after the launcher\n", name.c_str(), gone_after[name]);
  }
  // The plant saw it itself (the others may stop on the plant's end first).
  EXPECT_NE(read_file(lr.out() / "logs" / "plant.log").find("the launcher (pid"),
            std::string::npos);
}

TEST(Supervision, LoggerKilledAndRestartedCoversTheWholeRun) {
  std::string help;
  run(bin("gustguard-logger") + " --help", &help);
  if (help.find("--append") == std::string::npos) {
    GTEST_SKIP() << "gustguard-logger has no --append yet: a restarted logger cannot continue "
                    "the run";
  }
  TempDir tmp("sup-logger");
  LaunchRun lr(tmp, 19, kRunS, {"--restart", "logger"});
  ASSERT_TRUE(lr.wait_running(kFaultAtS)) << lr.log();
  ASSERT_EQ(kill(lr.pids().at("logger"), SIGKILL), 0);
  const int rc = lr.wait(180.0);
  EXPECT_EQ(rc, 3) << lr.log();
  const auto sup = read_json(lr.out() / "supervision.json");
  ASSERT_NE(event(sup, "logger", "restarted"), nullptr) << sup.dump(2);
  EXPECT_TRUE(sup["lost"].empty()) << sup.dump(2);
  EXPECT_NE(read_json(lr.out() / "manifest.json")["services"]["logger"]["command_line"]
                .get<std::string>()
                .find("--append"),
            std::string::npos);
  // The outputs cover the whole run, not the part after the restart.
  const Csv tr = read_csv(lr.out() / "trajectory.csv");
  ASSERT_FALSE(tr.rows.empty());
  EXPECT_NEAR(tr.column("t").front(), 0.0, 0.01);
  EXPECT_NEAR(tr.column("t").back(), kRunS, 0.01);
  EXPECT_EQ(read_json(lr.out() / "summary.json")["supervision"], sup);
}

// The logger stalled (SIGSTOP) for 4.5 s of a lockstep run that lasts about 2 s: the plant ends
// first and keeps its last samples until the logger, continued, has taken every one of them.
TEST(Supervision, LoggerStalledInLockstepLosesNothing) {
  TempDir tmp("sup-logger-stall");
  LaunchRun lr(tmp, 19, kRunS, {}, "lockstep");
  ASSERT_TRUE(lr.wait_running(0.1)) << lr.log();
  const pid_t logger = lr.pids().at("logger");
  ASSERT_EQ(kill(logger, SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(4500));
  ASSERT_EQ(kill(logger, SIGCONT), 0);
  const int rc = lr.wait(120.0);
  EXPECT_EQ(rc, 0) << lr.log();
  const Csv tr = read_csv(lr.out() / "trajectory.csv");
  EXPECT_EQ(tr.rows.size(), static_cast<size_t>(std::lround(kRunS / 1e-3)) + 1);
  const std::string plant = read_file(lr.out() / "logs" / "plant.log");
  EXPECT_EQ(plant.find("not every reader acknowledged"), std::string::npos) << plant;
  EXPECT_NE(read_file(lr.out() / "logs" / "logger.log").find("(0 missing)"), std::string::npos);
}

// --standby: the primary worker killed mid-gust; the standby's plans drive indi from then on.
TEST(Supervision, WorkerKilledMidGustTheStandbyTakesOver) {
  TempDir tmp("sup-standby");
  LaunchRun lr(tmp, 19, kRunS, {"--standby"});
  ASSERT_TRUE(lr.wait_running(kFaultAtS)) << lr.log();
  ASSERT_EQ(lr.pids().count("standby"), 1u) << lr.log();
  ASSERT_EQ(kill(lr.pids().at("nmpc"), SIGKILL), 0);
  const int rc = lr.wait(120.0);
  EXPECT_EQ(rc, 3) << lr.log();
  const auto sup = read_json(lr.out() / "supervision.json");
  EXPECT_EQ(sup["lost"], nlohmann::json::array({"nmpc"})) << sup.dump(2);
  const auto summary = read_json(lr.out() / "summary.json");
  const auto& indi = summary["distributed"]["services"]["indi"]["status"];
  EXPECT_EQ(indi["plan_takeovers"].get<long>(), 1) << indi.dump(2);
  EXPECT_GT(summary["distributed"]["services"]["standby"]["status"]["solves"].get<long>(), 0);
  // The standby's plans drive indi to the end: fresh, no fallback, the LCO removed.
  const Csv tr = read_csv(lr.out() / "trajectory.csv");
  EXPECT_NEAR(tr.column("t").back(), kRunS, 0.01);
  // Fresh: at most a tenth of the last 0.5 s on a plan older than 5 ticks (one 100 ms stall of
  // the VM, seen once in a CI run, makes 10 ticks; a standby that stopped delivering makes 50),
  // and never the fallback.
  {
    const auto t = tr.column("t");
    const auto age = tr.column("plan_age");
    long n = 0, old = 0;
    for (size_t i = 0; i < t.size(); i += 10) {
      if (t[i] < kRunS - 0.5) continue;
      ++n;
      if (age[i] > 5.0) ++old;
    }
    EXPECT_GT(n, 40);
    EXPECT_LE(old, n / 10) << old << " of the last " << n << " ticks on a plan older than 5 ticks";
  }
  EXPECT_EQ(column_max(tr, "fallback", kRunS - 0.5, kRunS), 0.0);
  EXPECT_LT(summary["lco_pitch_amplitude_deg"].get<double>(), 0.5) << summary.dump(2);
  // For the figures in docs/latency.md: the longest run of ticks without a fresh plan.
  const auto t = tr.column("t");
  const auto age = tr.column("plan_age");
  int longest = 0;
  for (size_t i = 0; i < t.size(); i += 10) longest = std::max(longest, static_cast<int>(age[i]));
  std::printf("standby take-over: largest plan age %d ticks\n", longest);
}

// Lockstep: the standby's plan of the tick is the primary's to the bit, so the run with the
// primary killed equals the in-process run.
TEST(Supervision, LockstepWorkerKilledTheStandbyRunEqualsInProcess) {
  TempDir tmp("sup-standby-ls");
  constexpr double kLockstepRunS = 6.0;
  LaunchRun lr(tmp, 19, kLockstepRunS, {"--standby", "--clock", "lockstep"});
  ASSERT_TRUE(lr.wait_running(0.8)) << lr.log();
  ASSERT_EQ(kill(lr.pids().at("nmpc"), SIGKILL), 0);
  const int rc = lr.wait(180.0);
  EXPECT_EQ(rc, 3) << lr.log();
  const auto summary = read_json(lr.out() / "summary.json");
  const auto& indi = summary["distributed"]["services"]["indi"]["status"];
  ASSERT_EQ(indi["plan_takeovers"].get<long>(), 1) << "killed after the run?\n" << indi.dump(2);
  EXPECT_EQ(indi["workers_lost"].get<long>(), 1) << indi.dump(2);

  const fs::path scenario = tmp.path() / "fault.yaml";
  ASSERT_EQ(run(bin("gustguard-sim") + " --scenario " + scenario.string() + " --out " +
                (tmp.path() / "ref").string() + " --log-level warn"),
            0);
  expect_same_trajectory(tmp.path() / "ref" / "trajectory.csv", lr.out() / "trajectory.csv",
                         "standby take-over");
  if (HasFailure()) {
    // What the take-over looked like from indi and the standby (plan sources, shifted plans).
    for (const char* s : {"indi", "standby"})
      std::printf("--- %s.log\n%s", s,
                  read_file(lr.out() / "logs" / (std::string(s) + ".log")).c_str());
    std::printf("--- indi status\n%s\n", indi.dump(2).c_str());
  }
}
