// The short version of the study suites (gustguard-sim --suite ... --quick): they run end to end
// and their results keep the invariants the study rests on.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "run_helpers.hpp"

using gg_test::source_path;
using gg_test::TempDir;
using nlohmann::json;

namespace {

int run(const std::string& args, std::string* output) {
  const std::string cmd =
      std::string(GUSTGUARD_BINARY_DIR) + "/bin/gustguard-sim " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 1024> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) *output += buf.data();
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

namespace fs = std::filesystem;

// The newest of the simulator and the scenarios it reads: a suite result older than this is
// stale.
fs::file_time_type inputs_time() {
  auto t = fs::last_write_time(std::string(GUSTGUARD_BINARY_DIR) + "/bin/gustguard-sim");
  for (const auto& e : fs::directory_iterator(source_path("deploy/scenarios"))) {
    t = std::max(t, fs::last_write_time(e.path()));
  }
  for (const auto& e : fs::directory_iterator(source_path("deploy/params"))) {
    t = std::max(t, fs::last_write_time(e.path()));
  }
  return t;
}

// CTest runs every case of this file in a process of its own: the quick paper suite is run once
// into the build tree (under a lock, for parallel cases) and reused while its inputs are older.
class PaperSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(GUSTGUARD_BINARY_DIR) / "tests" / "suite_cache" / "paper_quick";
    fs::create_directories(dir_.parent_path());
    const int lock = ::open((dir_.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    const fs::path summary = dir_ / "summary.json";
    if (fs::exists(summary) && fs::last_write_time(summary) > inputs_time()) {
      rc_ = 0;
    } else {
      fs::remove_all(dir_);
      rc_ = run("--suite paper --quick --no-figures --workers 2 --log-level warn --out '" +
                    dir_.string() + "'",
                &out_);
    }
    if (rc_ == 0) summary_ = json::parse(gg_test::read_file(summary));
    if (lock >= 0) ::close(lock);  // releases the lock
  }
  void SetUp() override { ASSERT_EQ(rc_, 0) << out_; }

  static fs::path dir_;
  static int rc_;
  static std::string out_;
  static json summary_;
};
fs::path PaperSuite::dir_;
int PaperSuite::rc_ = -1;
std::string PaperSuite::out_;
json PaperSuite::summary_;

}  // namespace

TEST_F(PaperSuite, ReportsEverySchemeAndBound) {
  for (const char* s :
       {"open_loop", "nmpc", "robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online"}) {
    for (const char* k : {"peak_plunge_m", "peak_pitch_deg", "plunge_reduction_pct",
                          "pitch_reduction_pct", "lco_pitch_amplitude_deg", "time_above_20deg_s"}) {
      EXPECT_TRUE(summary_["schemes"][s].contains(k)) << s << "." << k;
    }
  }
  for (const char* k :
       {"nmpc_6p67hz", "nmpc_100hz", "indi_robust_nmpc", "residue_sup", "online_mean"}) {
    EXPECT_GT(summary_["wbar"][k].get<double>(), 0.0) << k;
  }
  EXPECT_TRUE(summary_["prescient"].contains("peak_pitch_deg"));
  EXPECT_TRUE(summary_["prescient"].contains("pitch_reduction_pct"));
  const std::string report = gg_test::read_file(dir_ / "report.md");
  EXPECT_NE(report.find("33.70"), std::string::npos);  // the paper's figures stand beside ours
  EXPECT_NE(report.find("3500"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "manifest.json"));
}

TEST_F(PaperSuite, EveryClosedLoopSchemeRemovesTheLco) {
  for (const char* s : {"nmpc", "robust_nmpc", "indi_robust_nmpc", "indi_robust_nmpc_online"}) {
    EXPECT_LT(summary_["schemes"][s]["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s;
  }
}

TEST_F(PaperSuite, PitchOrderingOfTheSchemes) {
  const auto& s = summary_["schemes"];
  const double n = s["nmpc"]["peak_pitch_deg"], r = s["robust_nmpc"]["peak_pitch_deg"],
               i = s["indi_robust_nmpc"]["peak_pitch_deg"], o = s["open_loop"]["peak_pitch_deg"];
  // The paper's ordering: INDI-coupled robust NMPC reduces the peak most, then robust NMPC, then
  // nominal NMPC (which, minimising a quadratic cost over 0.15 s without an active pitch
  // constraint, does not cut the peak on this model: docs/results.md).
  EXPECT_LE(i, r);
  EXPECT_LE(r, n);
  EXPECT_LE(n, o + 0.05);
  // Nothing beats the prescient bound (it is a bound on every flap history of 10 ms steps).
  EXPECT_GE(i, summary_["prescient"]["peak_pitch_deg"].get<double>() - 0.05);
}

TEST_F(PaperSuite, OnlineBoundRelaxesTheOfflineOne) {
  EXPECT_LT(summary_["wbar"]["online_mean"].get<double>(),
            summary_["wbar"]["nmpc_100hz"].get<double>());
}

TEST(Suite, IndiCoupledKeepsG33WithinTheLimit) {
  // At G = 3.3 m/s the open loop just exceeds 20 deg; the INDI-coupled scheme stays inside.
  TempDir tmp("suite_g33");
  for (const char* base : {"openloop_g4", "indi_robust_nmpc_online_g4"}) {
    std::string text =
        gg_test::read_file(source_path(std::string("deploy/scenarios/") + base + ".yaml"));
    const auto p = text.find("amplitude_mps: 4");
    ASSERT_NE(p, std::string::npos);
    text.replace(p, 16, "amplitude_mps: 3.3");
    const auto file = tmp.path() / (std::string(base) + "_g33.yaml");
    std::ofstream(file) << text;
    const auto r = gg_test::run_sim(file.string(), tmp.path() / base);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    if (std::string(base) == "openloop_g4") {
      EXPECT_GT(r.summary["peak_pitch_deg"].get<double>(), 20.0);
    } else {
      EXPECT_LE(r.summary["peak_pitch_deg"].get<double>(), 20.0);
      EXPECT_EQ(r.summary["time_above_20deg_s"].get<double>(), 0.0);
    }
  }
}

TEST(Suite, SmallGustMapRunsAndIndiHoldsAtLeastOpenLoop) {
  TempDir tmp("suite_gustmap");
  std::string out;
  ASSERT_EQ(run("--suite gustmap --quick --no-figures --workers 2 --log-level warn --out '" +
                    (tmp.path() / "map").string() + "'",
                &out),
            0)
      << out;
  const json s = json::parse(gg_test::read_file(tmp.path() / "map/summary.json"));
  EXPECT_EQ(s["cells"].size(),
            s["amplitudes_mps"].size() * s["frequencies_hz"].size() * s["schemes"].size());
  for (double f : s["frequencies_hz"]) {
    double ol = -1, indi = -1;
    for (const auto& c : s["largest_amplitude"]) {
      if (c["frequency_hz"] != f) continue;
      if (c["scheme"] == "open_loop") ol = c["largest_amplitude_mps"];
      if (c["scheme"] == "indi_robust_nmpc") indi = c["largest_amplitude_mps"];
    }
    EXPECT_GE(ol, 0.0);
    EXPECT_GE(indi, ol) << "f = " << f;
  }
}

// The paper's published figures are data (deploy/reference/zhang_wang_2024.yaml), validated on
// load: a bad value stops the suite before any run with the file, the key and what was expected.
TEST(Suite, BadPublishedFiguresAreRefusedWithFileAndKey) {
  TempDir tmp("suite_published");
  std::string text = gg_test::read_file(source_path("deploy/reference/zhang_wang_2024.yaml"));
  const std::string good = "nmpc_100hz: 1200";
  ASSERT_NE(text.find(good), std::string::npos);
  text.replace(text.find(good), good.size(), "nmpc_100hz: -1200");
  const fs::path file = tmp.path() / "zhang_wang_2024.yaml";
  std::ofstream(file) << text;
  ::setenv("GUSTGUARD_REFERENCE_DIR", tmp.path().c_str(), 1);
  std::string out;
  const int rc = run("--suite paper --quick --no-figures --workers 1 --log-level warn --out '" +
                         (tmp.path() / "paper").string() + "'",
                     &out);
  ::unsetenv("GUSTGUARD_REFERENCE_DIR");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find(file.string()), std::string::npos) << out;
  EXPECT_NE(out.find("wbar.nmpc_100hz"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(tmp.path() / "paper" / "runs" / "open_loop")) << "ran before the check";
}

namespace {

// A robustness study small enough for CI: three draws of two schemes, one second each.
std::string small_study(const fs::path& dir) {
  const fs::path p = dir / "study.yaml";
  std::ofstream(p) << "name: small\ndraws: 3\nquick_draws: 3\nseed: 7\nduration_s: 1.0\n"
                      "gust_mps: 4.0\nschemes:\n  open_loop: openloop_g4\n  nmpc: nmpc_100hz_g4\n"
                      "factors:\n  k_a0: {scale: [0.8, 1.2]}\n  flap: {scale: [0.5, 1.5]}\n"
                      "  sensor_delay_ms: {value: [0, 3]}\n"
                      "noise_std: [1.0e-4, 1.0e-3, 1.0e-3, 1.0e-2, 1.0e-3]\n"
                      "noise_scale: [0.0, 1.0]\n";
  return p.string();
}

// The summary without what depends on the wall clock.
json without_wall_times(json s) {
  s.erase("wall_s");
  for (json& r : s["runs"]) r.erase("wall_s");
  return s;
}

}  // namespace

// `--shard I/N` runs share I of the draws and `--merge` combines the shares into the summary a
// single run writes: equal to it but for wall times, whatever the number of shards.
TEST(Suite, RobustnessShardsMergeIntoTheSingleRunsSummary) {
  TempDir tmp("robustness_shards");
  const std::string study = small_study(tmp.path());
  const std::string common =
      " --suite robustness --no-figures --workers 1 --log-level warn --study '" + study + "'";
  std::string out;
  ASSERT_EQ(run(common + " --out '" + (tmp.path() / "one").string() + "'", &out), 0) << out;
  std::string dirs;
  for (int i = 1; i <= 2; ++i) {
    const fs::path d = tmp.path() / ("shard" + std::to_string(i));
    ASSERT_EQ(run(common + " --shard " + std::to_string(i) + "/2 --out '" + d.string() + "'", &out),
              0)
        << out;
    ASSERT_TRUE(fs::exists(d / "partial.json"));
    dirs += " '" + d.string() + "'";
  }
  ASSERT_EQ(run("--merge" + dirs + " --no-figures --log-level warn --out '" +
                    (tmp.path() / "merged").string() + "'",
                &out),
            0)
      << out;
  const json one = json::parse(gg_test::read_file(tmp.path() / "one" / "summary.json"));
  const json merged = json::parse(gg_test::read_file(tmp.path() / "merged" / "summary.json"));
  EXPECT_EQ(one["runs"].size(), 6u);
  EXPECT_EQ(without_wall_times(one), without_wall_times(merged));
  EXPECT_NE(gg_test::read_file(tmp.path() / "merged" / "report.md").find("| nmpc | 3 |"),
            std::string::npos);
  // Draws differ in their plant (the factors are drawn per draw).
  EXPECT_NE(one["runs"][0]["factors"]["k_a0"], one["runs"][2]["factors"]["k_a0"]);

  // A shard missing, or given twice, is refused with the file and what was expected.
  EXPECT_EQ(run("--merge '" + (tmp.path() / "shard1").string() + "' --log-level warn --out '" +
                    (tmp.path() / "bad").string() + "'",
                &out),
            2);
  EXPECT_NE(out.find("expected all 2 shards"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run(common + " --shard 3/2 --out '" + (tmp.path() / "x").string() + "'", &out), 2);
  EXPECT_NE(out.find("expected I/N"), std::string::npos) << out;
}

// A study file is validated as a scenario is: file, key and what was expected.
TEST(Suite, BadRobustnessStudyIsRefusedWithFileAndKey) {
  TempDir tmp("robustness_bad");
  const fs::path p = tmp.path() / "bad.yaml";
  std::ofstream(p)
      << "draws: 3\nschemes:\n  nmpc: nmpc_100hz_g4\nfactors:\n  wingspan: {scale: [1, 2]}\n";
  std::string out;
  EXPECT_EQ(run("--suite robustness --no-figures --log-level warn --study '" + p.string() +
                    "' --out '" + (tmp.path() / "o").string() + "'",
                &out),
            2);
  EXPECT_NE(out.find("factors.wingspan"), std::string::npos) << out;
  EXPECT_NE(out.find(p.string()), std::string::npos) << out;
}

// deploy/experiments/study-parallel.sh: GNU parallel runs the shards (here, two at a time) and
// the merge gives the single run's summary.
TEST(Suite, RobustnessUnderGnuParallelMergesIntoTheSingleRunsSummary) {
  if (std::system("command -v parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (deploy/install-deps.sh installs it)";
  }
  TempDir tmp("robustness_parallel");
  const std::string study = small_study(tmp.path());
  std::string out;
  ASSERT_EQ(run("--suite robustness --no-figures --workers 1 --log-level warn --study '" + study +
                    "' --out '" + (tmp.path() / "one").string() + "'",
                &out),
            0)
      << out;
  const std::string cmd = source_path("deploy/experiments/study-parallel.sh") + " --out '" +
                          (tmp.path() / "par").string() + "' --shards 3 --jobs 2 --bin '" +
                          std::string(GUSTGUARD_BINARY_DIR) + "/bin' -- --study '" + study +
                          "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 1024> buf{};
  std::string log;
  while (fgets(buf.data(), buf.size(), p) != nullptr) log += buf.data();
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_NE(log.find("shard 3/3 done"), std::string::npos) << log;
  const json one = json::parse(gg_test::read_file(tmp.path() / "one" / "summary.json"));
  const json par = json::parse(gg_test::read_file(tmp.path() / "par" / "summary.json"));
  EXPECT_EQ(without_wall_times(one), without_wall_times(par));
}

// `--suite flowspeed --quick`: the linearisation at rest loses stability just above the model's
// 15 m/s (the LCO there is subcritical: the gust throws the wing onto it), and the two branches
// coexist below the flutter speed (hysteresis); every scheme is flown at other airspeeds.
TEST(Suite, FlowSpeedSweepShowsTheSubcriticalBranchAndTheFlutterSpeed) {
  TempDir tmp("flowspeed");
  std::string out;
  ASSERT_EQ(run("--suite flowspeed --quick --no-figures --log-level warn --out '" +
                    tmp.path().string() + "'",
                &out),
            0)
      << out;
  const json s = json::parse(gg_test::read_file(tmp.path() / "summary.json"));
  const double uf = s["flutter_speed_mps"];
  EXPECT_GT(uf, 15.0);
  EXPECT_LT(uf, 17.0);
  auto at = [&](const char* branch, double U) {
    for (const json& p : s["open_loop"][branch]) {
      if (std::fabs(p["U"].get<double>() - U) < 1e-9)
        return p["lco_pitch_amplitude_deg"].get<double>();
    }
    ADD_FAILURE() << branch << " has no " << U;
    return -1.0;
  };
  // At 12 m/s a small start decays while the large one keeps an LCO of several degrees.
  EXPECT_LT(at("up", 12.0), 0.05);
  EXPECT_GT(at("down", 12.0), 1.0);
  EXPECT_GT(at("up", 20.0), 0.1);  // above the flutter speed the small start grows
  ASSERT_EQ(s["schemes"].size(), 5u);
  for (const json& sc : s["schemes"]) EXPECT_EQ(sc["points"].size(), 2u) << sc["scheme"];
}

// `--suite recovery --quick`: every scheme brings the wing back from 10 deg without a gust, and
// the report counts the starts outside each scheme's tightened set.
TEST(Suite, RecoveryFromOutsideTheConstraintsIsMapped) {
  TempDir tmp("recovery");
  std::string out;
  ASSERT_EQ(run("--suite recovery --quick --no-figures --log-level warn --out '" +
                    tmp.path().string() + "'",
                &out),
            0)
      << out;
  const json s = json::parse(gg_test::read_file(tmp.path() / "summary.json"));
  ASSERT_EQ(s["schemes"].size(), 5u);
  for (const json& sc : s["schemes"]) {
    EXPECT_EQ(sc["starts"].get<long>(), 2) << sc["scheme"];
    EXPECT_EQ(sc["points"][0]["outcome"], "R") << sc["scheme"];
    EXPECT_GE(sc["outside"].get<long>(), 1) << sc["scheme"];  // 30 deg is outside every set
    EXPECT_LE(sc["step1_bound_deg"].get<double>(), 20.0);
  }
}
