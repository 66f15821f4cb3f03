// preview_nmpc on its G = 4 m/s scenario in gustguard-sim: with a gust sensor 100 ms ahead and 5 %
// noise the LCO goes and the peak comes within 5 % of the prescient bound's reduction; a lost
// sensor falls back to the decay law, counted, and the LCO still goes.
#include <gtest/gtest.h>

#include <fstream>

#include "run_helpers.hpp"

using gg_test::run_sim;
using gg_test::source_path;
using gg_test::TempDir;

namespace {

// docs/results.md, section 1: open loop 24.079 deg, prescient bound 22.392 deg at G = 4 m/s.
constexpr double kOpenLoopDeg = 24.079, kPrescientDeg = 22.392;

TEST(Preview, SensorAheadNearsThePrescientBoundAndRemovesTheLco) {
  TempDir tmp("cl_preview");
  const auto r = run_sim(source_path("deploy/scenarios/preview_nmpc_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double peak = r.summary["peak_pitch_deg"].get<double>();
  EXPECT_GE((kOpenLoopDeg - peak) / (kOpenLoopDeg - kPrescientDeg), 0.95) << peak;
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.01);
  EXPECT_EQ(r.summary["nmpc"]["failures"], 0);
  EXPECT_EQ(r.summary["preview"]["solves"], 501);
  EXPECT_EQ(r.summary["preview"]["fallback_solves"], 0);
  EXPECT_EQ(r.manifest["scenario"]["sensors"]["gust_preview"]["lead_ms"], 100.0);
}

TEST(Preview, LostSensorFallsBackToTheDecayLawCountedAndTheLcoStillGoes) {
  TempDir tmp("cl_preview_lost");
  std::string text = gg_test::read_file(source_path("deploy/scenarios/preview_nmpc_g4.yaml"));
  const std::string key = "seed: 1}";
  text.replace(text.find(key), key.size(), "seed: 1, outage_start_s: 0.1, outage_s: 0.2}");
  const auto file = tmp.path() / "lost.yaml";
  std::ofstream(file) << text;
  const auto r = run_sim(file.string(), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Reports stop after sample 99; the solves of ticks 11-30 (0.105-0.3 s: the newest report more
  // than 5 ms old) have no preview.
  EXPECT_EQ(r.summary["preview"]["fallback_solves"], 20);
  EXPECT_EQ(r.summary["nmpc"]["failures"], 0);
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.01);
  EXPECT_LT(r.summary["peak_pitch_deg"].get<double>(), kOpenLoopDeg);
}

}  // namespace
