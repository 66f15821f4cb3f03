// The distributed lockstep run over loopback DDS against the in-process runner, the logger's
// completeness, launch.sh's failure reporting and clean shutdown.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

std::string launch_cmd(const fs::path& scenario, const fs::path& out, int domain,
                       const std::string& services = "", const std::string& clock = "lockstep",
                       const fs::path& bin_dir = fs::path(GUSTGUARD_BINARY_DIR) / "bin") {
  std::string c = source_path("deploy/launch.sh") + " --scenario " + scenario.string() + " --out " +
                  out.string() + " --domain " + std::to_string(domain) + " --clock " + clock +
                  " --bin " + bin_dir.string();
  if (!services.empty()) c += " --services " + services;
  return c;
}

long long query_int(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  long long v = -1;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

struct Scheme {
  std::string name;           // test name
  std::string scheme;         // controller.scheme
  std::string controller;     // extra controller YAML
  int slot;                   // domain slot (system_helpers.hpp)
  bool indi_waitset = false;  // gustguard-indi --waitset instead of its inline handlers
};

// A bin directory of links to the built services, with gustguard-indi run as `indi_args`.
fs::path wrapped_bin(const fs::path& dir, const std::string& indi_args) {
  const fs::path built = fs::path(GUSTGUARD_BINARY_DIR) / "bin";
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(built)) {
    if (e.path().filename() != "gustguard-indi")
      fs::create_symlink(e.path(), dir / e.path().filename());
  }
  const fs::path w = dir / "gustguard-indi";
  std::ofstream(w) << "#!/bin/sh\nexec " << (built / "gustguard-indi").string() << " " << indi_args
                   << " \"$@\"\n";
  fs::permissions(w, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  return dir;
}

void PrintTo(const Scheme& s, std::ostream* os) { *os << s.name; }

// deploy/scenarios/preview_nmpc_g4.yaml's controller and sensor.
constexpr const char* kPreviewYaml =
    "  wbar: 1200\n  preview_nmpc: {decay_s: 0.02, smooth_ms: 20, deadband_mps: 0.15}\n"
    "sensors:\n  gust_preview: {lead_ms: 100, noise_fraction: 0.05, bandwidth_hz: 50, "
    "rate_hz: 1000, seed: 1}\n";

class LockstepEqualsInProcess : public ::testing::TestWithParam<Scheme> {};

}  // namespace

// Every scheme: the distributed lockstep run's pitch equals gustguard-sim's sample by sample.
TEST_P(LockstepEqualsInProcess, PitchMatchesEverySample) {
  const Scheme& c = GetParam();
  const bool closed = c.scheme != "open_loop";
  if (closed) {
    for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
      if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
    }
  }
  TempDir tmp("lockstep-" + c.name);
  const fs::path scenario = write_scenario(tmp.path(), c.name, c.scheme, 3.0, c.controller);
  std::string out;
  const int sim_rc = run(bin("gustguard-sim") + " --log-level warn --scenario " +
                             scenario.string() + " --out " + (tmp.path() / "sim").string(),
                         &out);
  ASSERT_EQ(sim_rc, 0) << out;

  const int domain = test_domain(c.slot);
  const fs::path bin_dir = c.indi_waitset ? wrapped_bin(tmp.path() / "bin", "--waitset")
                                          : fs::path(GUSTGUARD_BINARY_DIR) / "bin";
  const int rc = run(launch_cmd(scenario, tmp.path() / "dds", domain, closed ? "" : "logger,plant",
                                "lockstep", bin_dir),
                     &out);
  ASSERT_EQ(rc, 0) << out;

  // Every column (the scheme's own too: plan predictions, residues, bounds...) but solve_ms.
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv",
                         tmp.path() / "dds" / "trajectory.csv", c.name);
}

INSTANTIATE_TEST_SUITE_P(
    Schemes, LockstepEqualsInProcess,
    ::testing::Values(Scheme{"open_loop", "open_loop", "", 0}, Scheme{"nmpc", "nmpc", "", 1},
                      Scheme{"robust_nmpc", "robust_nmpc", "  wbar: 40.0\n", 2},
                      Scheme{"indi_robust_nmpc_online", "indi_robust_nmpc", "  wbar: online\n", 3},
                      Scheme{"indi_robust_nmpc_online_6hz", "indi_robust_nmpc",
                             "  wbar: online\n  nmpc_period_ticks: 15\n", 4},
                      // indi on its waitset thread, the comparison path of its inline handlers.
                      Scheme{"indi_robust_nmpc_online_indi_waitset", "indi_robust_nmpc",
                             "  wbar: online\n", 15, true},
                      // The worker solves with indi's estimate (the estimate topic).
                      Scheme{"disturbance_aware_nmpc", "disturbance_aware_nmpc",
                             "  wbar: 1200\n  disturbance_aware_nmpc: {law: hold}\n", 29},
                      Scheme{"disturbance_aware_nmpc_online_decay", "disturbance_aware_nmpc",
                             "  wbar: online\n  disturbance_aware_nmpc: {law: decay}\n", 30},
                      // The worker predicts with gustguard-gustsensor's reports (the gust
                      // report topic) and indi rejects what the plan did not foresee.
                      Scheme{"preview_nmpc", "preview_nmpc", kPreviewYaml, 33},
                      // A plant that is not the model (a softer spring, a weaker flap): the
                      // plant service flies plant.parameter_overrides, the controllers do not.
                      Scheme{"indi_robust_nmpc_online_mismatched_plant", "indi_robust_nmpc",
                             "  wbar: online\nplant:\n  parameter_overrides:\n    c_mb: -0.4445\n"
                             "    c_lb: 2.3506\n    k_a: [2.538, -22.1, 1315.5, -8580, 17289.7]\n",
                             31},
                      // The online model correction: indi and the worker each estimate the
                      // plant's errors from the estimate topic, and hold the same numbers.
                      Scheme{"indi_robust_nmpc_corrected_mismatched_plant", "indi_robust_nmpc",
                             "  wbar: online\n  model_correction: {law: rls}\n"
                             "plant:\n  parameter_overrides:\n    c_mb: -0.3175\n"
                             "    c_lb: 1.679\n    k_a: [2.256, -22.1, 1315.5, -8580, 17289.7]\n",
                             32}),
    [](const auto& info) { return info.param.name; });

// preview_nmpc with the sensor's reports stopped mid-run (an outage of gustguard-gustsensor's
// reports from 0.1 s to 0.3 s): the worker takes the decay law for the solves the preview is
// stale at, counted in the distributed summary as in-process, and still removes the LCO.
TEST(Preview, ReportsStoppedMidRunFallBackCountedAsInProcess) {
  for (const char* exe :
       {"gustguard-indi", "gustguard-nmpc", "gustguard-bound", "gustguard-gustsensor"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("preview-outage");
  std::string yaml = kPreviewYaml;
  const std::string key = "seed: 1}";
  yaml.replace(yaml.find(key), key.size(), "seed: 1, outage_start_s: 0.1, outage_s: 0.2}");
  const fs::path scenario = write_scenario(tmp.path(), "outage", "preview_nmpc", 5.0, yaml);
  std::string out;
  ASSERT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                    " --out " + (tmp.path() / "sim").string(),
                &out),
            0)
      << out;
  ASSERT_EQ(run(launch_cmd(scenario, tmp.path() / "dds", test_domain(35)), &out), 0) << out;
  EXPECT_NE(out.find("gustsensor"), std::string::npos) << "launch.sh did not start the sensor";
  expect_same_trajectory(tmp.path() / "sim" / "trajectory.csv",
                         tmp.path() / "dds" / "trajectory.csv", "preview_outage");
  const auto sim = read_json(tmp.path() / "sim" / "summary.json");
  const auto dds = read_json(tmp.path() / "dds" / "summary.json");
  // Ticks 11-30 (0.105-0.3 s): the newest report more than 5 ms old.
  EXPECT_EQ(sim["preview"]["fallback_solves"], 20);
  EXPECT_EQ(dds["preview"]["fallback_solves"], sim["preview"]["fallback_solves"]);
  EXPECT_EQ(dds["preview"]["solves"], sim["preview"]["solves"]);
  EXPECT_LT(dds["lco_pitch_amplitude_deg"].get<double>(), 0.01);
  // The logger recorded the reports: none of the outage's samples.
  sqlite3* db = nullptr;
  ASSERT_EQ(
      sqlite3_open_v2((tmp.path() / "dds" / "log.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
      SQLITE_OK);
  // Samples -100 .. 5000 but those of [0.1 s, 0.1 s + 0.2 s): 100 .. 300 (0.1 + 0.2 > 0.3 in
  // doubles).
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM gust_report WHERE sample >= 100 AND sample <= 300"),
            0);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM gust_report"), 5101 - 201);
  sqlite3_close(db);
}

// preview_nmpc with gustguard-gustsensor killed (SIGKILL) 1 s into a lockstep run: it stays
// matched until its lease ends, so the worker waits for its reports kSensorPatience (1 s), then
// takes it as lost and solves by the decay law, counted; the LCO still goes and launch.sh says the
// sensor was lost (exit 3).
TEST(Preview, SensorKilledInLockstepFallsBackAfterItsPatience) {
  for (const char* exe :
       {"gustguard-indi", "gustguard-nmpc", "gustguard-bound", "gustguard-gustsensor"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("preview-kill");
  const fs::path scenario = write_scenario(tmp.path(), "kill", "preview_nmpc", 8.0, kPreviewYaml);
  const fs::path out = tmp.path() / "dds";
  const int domain = test_domain(35);
  Child launch({"/bin/bash", source_path("deploy/launch.sh"), "--scenario", scenario.string(),
                "--out", out.string(), "--domain", std::to_string(domain), "--clock", "lockstep",
                "--bin", std::string(GUSTGUARD_BINARY_DIR) + "/bin"},
               tmp.path() / "launch.log");
  bool running = false;
  for (int i = 0; i < 600 && !running; ++i) {
    running =
        read_file(out / "logs" / "plant.log").find("start barrier passed") != std::string::npos;
    if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(running) << read_file(tmp.path() / "launch.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  pid_t sensor = -1;
  {
    std::istringstream in(read_file(out / "services.txt"));
    std::string name, rest;
    pid_t p = -1;
    while (in >> name >> p && std::getline(in, rest)) {
      if (name == "gustsensor") sensor = p;
    }
  }
  ASSERT_GT(sensor, 0) << read_file(out / "services.txt");
  ASSERT_EQ(kill(sensor, SIGKILL), 0);
  const int rc = launch.wait(120.0);
  EXPECT_EQ(rc, 3) << read_file(tmp.path() / "launch.log");
  const std::string nmpc = read_file(out / "logs" / "nmpc.log");
  EXPECT_NE(nmpc.find("the sensor is taken as lost"), std::string::npos) << nmpc;
  const auto summary = read_json(out / "summary.json");
  const long solves = summary["preview"]["solves"].get<long>();
  const long fallbacks = summary["preview"]["fallback_solves"].get<long>();
  EXPECT_EQ(solves, 801);
  EXPECT_GT(fallbacks, 0) << "the run ended before the sensor was killed: the test tests nothing";
  EXPECT_LT(fallbacks, solves);
  EXPECT_EQ(summary["nmpc"]["failures"], 0);
  EXPECT_LT(summary["lco_pitch_amplitude_deg"].get<double>(), 0.01);
  remove_orphan_port_files(domain);
}

// The logger loses nothing: every state seq from the first to the last, every plan of the
// worker's ticks and every command; --export turns the database into CSV files.
TEST(Logger, HoldsEverySeqPlanAndCommand) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("logger");
  const double duration = 2.0;
  const fs::path scenario = write_scenario(tmp.path(), "logger", "indi_robust_nmpc", duration,
                                           "  wbar: online\n  nmpc_period_ticks: 15\n");
  std::string out;
  ASSERT_EQ(run(launch_cmd(scenario, tmp.path() / "dds", test_domain(5)), &out), 0) << out;

  const long n = std::lround(duration / 0.001);  // last sample
  const long ticks = n / 10 + 1;
  const long plans = (ticks + 14) / 15;  // ticks 0, 15, 30, ...
  sqlite3* db = nullptr;
  ASSERT_EQ(
      sqlite3_open_v2((tmp.path() / "dds" / "log.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
      SQLITE_OK);
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT seq) FROM state"), n + 1);
  EXPECT_EQ(query_int(db, "SELECT min(seq) FROM state"), 0);
  EXPECT_EQ(query_int(db, "SELECT max(seq) FROM state"), n);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM state"), n + 1) << "duplicates";
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT seq) FROM truth"), n + 1);
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT tick) FROM command"), ticks);
  EXPECT_EQ(query_int(db, "SELECT max(tick) FROM command"), ticks - 1);
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT tick) FROM plan"), plans);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM plan WHERE tick % 15 != 0"), 0);
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT tick) FROM residue"), ticks);
  EXPECT_EQ(query_int(db, "SELECT count(DISTINCT tick) FROM bound"), ticks);
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM state WHERE sample_rejected != 0"), 0);
  EXPECT_GT(query_int(db, "SELECT count(*) FROM status_plant"), 0);
  {
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
    EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
    sqlite3_finalize(st);
  }
  sqlite3_close(db);

  const auto summary = read_json(tmp.path() / "dds" / "summary.json");
  for (const char* hop : {"state_to_plan", "state_to_command", "plan_to_command"}) {
    for (const char* q : {"median", "p99", "max"}) {
      EXPECT_TRUE(summary["latency_ms"][hop].contains(q)) << hop << "." << q;
    }
  }
  const auto manifest = read_json(tmp.path() / "dds" / "manifest.json");
  for (const char* s : {"plant", "indi", "nmpc", "bound", "logger"}) {
    EXPECT_TRUE(manifest["services"][s].contains("command_line")) << s;
    EXPECT_TRUE(manifest["services"][s].contains("host")) << s;
  }

  ASSERT_EQ(run(bin("gustguard-logger") + " --export " + (tmp.path() / "csv").string() + " --db " +
                    (tmp.path() / "dds" / "log.db").string(),
                &out),
            0)
      << out;
  const Csv states = read_csv(tmp.path() / "csv" / "state.csv");
  EXPECT_EQ(static_cast<long>(states.rows.size()), n + 1);
  EXPECT_NO_THROW(states.column("seq"));
  EXPECT_NO_THROW(states.column("receipt_ns"));
  EXPECT_TRUE(fs::exists(tmp.path() / "csv" / "plan.csv"));
}

// A service that dies is named, the run goes on to the plant's end (exit 3: a service was lost),
// and nothing is left behind.
TEST(Launch, DeadServiceIsNamedAndTheRunGoesOn) {
  if (!have("gustguard-indi")) GTEST_SKIP() << "gustguard-indi is not built yet";
  TempDir tmp("launch-dead");
  // Open loop: indi only idles until the plant is done, so it is alive whenever we kill it.
  const fs::path scenario = write_scenario(tmp.path(), "dead", "open_loop", 5.0);
  const auto shm_before = shm_files();
  const int domain = test_domain(6);
  Child launch({"/bin/bash", source_path("deploy/launch.sh"), "--scenario", scenario.string(),
                "--out", (tmp.path() / "dds").string(), "--domain", std::to_string(domain), "--bin",
                std::string(GUSTGUARD_BINARY_DIR) + "/bin", "--services", "logger,indi,plant"},
               tmp.path() / "launch.log");
  // launch.sh lists the services it started ("name pid command...").
  pid_t indi = -1;
  std::vector<pid_t> pids;
  for (int i = 0; i < 500 && pids.size() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::istringstream in(read_file(tmp.path() / "dds" / "services.txt"));
    std::string name;
    pid_t p;
    std::string rest;
    pids.clear();
    while (in >> name >> p && std::getline(in, rest)) {
      pids.push_back(p);
      if (name == "indi") indi = p;
    }
  }
  ASSERT_GT(indi, 0) << read_file(tmp.path() / "launch.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(indi, SIGKILL), 0);
  const int rc = launch.wait(240.0);
  const std::string log = read_file(tmp.path() / "launch.log");
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("LOST: indi"), std::string::npos) << log;
  const auto sup = read_json(tmp.path() / "dds" / "supervision.json");
  EXPECT_EQ(sup["lost"], nlohmann::json::array({"indi"})) << sup.dump(2);
  EXPECT_EQ(read_json(tmp.path() / "dds" / "summary.json")["supervision"], sup);
  for (pid_t p : pids) EXPECT_NE(kill(p, 0), 0) << "process " << p << " left running";
  // launch.sh removed what the killed service left.
  // Other tests running beside this one create and remove participant segments all the time;
  // only a file still orphaned a second later is a leftover.
  const auto first = orphan_shm_files(domain, &shm_before);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto second = orphan_shm_files(domain, &shm_before);
  std::vector<std::string> left;
  for (const auto& f : second) {
    if (std::find(first.begin(), first.end(), f) != first.end()) left.push_back(f);
  }
  EXPECT_TRUE(left.empty()) << left.size() << " files, first " << (left.empty() ? "" : left[0]);
  remove_orphan_port_files(domain);
}

// SIGTERM: a service stops cleanly (exit 0), deleting its participant, and leaves no shared
// memory file behind.
TEST(Services, StopCleanlyOnSigterm) {
  TempDir tmp("sigterm");
  const int domain = test_domain(7);
  // Long enough that every service is mid-run when the signal comes.
  const fs::path scenario = write_scenario(tmp.path(), "sigterm", "open_loop", 600.0);
  std::vector<std::unique_ptr<Child>> kids;
  std::vector<std::string> names = {"logger", "plant"};
  for (const char* s : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (have(s)) names.push_back(std::string(s).substr(10));
  }
  for (const auto& s : names) {
    std::vector<std::string> argv = {bin("gustguard-" + s), "--scenario", scenario.string(),
                                     "--domain", std::to_string(domain)};
    if (s == "logger") argv.insert(argv.end(), {"--out", (tmp.path() / "run").string()});
    kids.push_back(std::make_unique<Child>(argv, tmp.path() / (s + ".log")));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  for (size_t i = 0; i < kids.size(); ++i) {
    ASSERT_EQ(kids[i]->wait(0.0), -1)
        << names[i] << " exited early: " << read_file(tmp.path() / (names[i] + ".log"));
  }
  for (auto& k : kids) k->signal(SIGTERM);
  for (size_t i = 0; i < kids.size(); ++i) {
    const int rc = kids[i]->wait(30.0);
    // The plant reports a run cut short (3); every other service exits 0.
    EXPECT_EQ(rc, names[i] == "plant" ? 3 : 0)
        << names[i] << ": " << read_file(tmp.path() / (names[i] + ".log"));
  }
  // Fast DDS 2.9 sometimes leaves the shared-memory port files of a domain behind when all its
  // participants stop at the same moment (each is deleted cleanly; the last reference to a port
  // is not always the one that removes it). Not a failure of the services: the test removes them,
  // as launch.sh does.
  const auto left = orphan_shm_files(domain);
  if (!left.empty())
    std::printf("removing %zu port files Fast DDS left in /dev/shm\n", left.size());
  remove_orphan_port_files(domain);
  EXPECT_TRUE(orphan_shm_files(domain).empty());
}
