// gustguard-sim end to end on the open-loop scenarios: the figures of docs/model.md, and the run
// directory's files in the documented format.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "run_helpers.hpp"

using gg_test::run_sim;
using gg_test::source_path;
using gg_test::TempDir;

TEST(Sim, OpenLoopG4ReproducesTheModelFigures) {
  TempDir tmp("sim_ol4");
  const auto r = run_sim(source_path("deploy/scenarios/openloop_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NEAR(r.summary["max_pitch_deg"].get<double>(), 24.08, 0.02);
  EXPECT_NEAR(r.summary["min_pitch_deg"].get<double>(), -4.50, 0.02);
  EXPECT_NEAR(r.summary["peak_pitch_deg"].get<double>(), 24.08, 0.02);
  EXPECT_NEAR(r.summary["peak_plunge_m"].get<double>(), 9.45e-3, 0.05e-3);
  // The settled LCO band -4.12 .. 5.52 deg: half of it.
  EXPECT_NEAR(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.5 * (5.52 + 4.12), 0.03);
  EXPECT_EQ(r.summary["scenario"], "openloop_g4");
  EXPECT_EQ(r.summary["controller"], "open_loop");
  EXPECT_DOUBLE_EQ(r.summary["duration_s"].get<double>(), 5.0);
}

TEST(Sim, TrajectoryHasOneRowPerMillisecond) {
  TempDir tmp("sim_rows");
  const auto r = run_sim(source_path("deploy/scenarios/openloop_g1.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(gg_test::read_file(r.dir / "trajectory.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,h,alpha,hdot,alphadot,beta,beta_c,gust");
  long rows = 0;
  double last_t = -1;
  while (std::getline(in, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_NEAR(t, rows * 1e-3, 1e-9);
    last_t = t;
    ++rows;
  }
  EXPECT_EQ(rows, 5001);
  EXPECT_NEAR(last_t, 5.0, 1e-9);
}

TEST(Sim, ManifestMakesTheRunReproducible) {
  TempDir tmp("sim_manifest");
  const auto r = run_sim(source_path("deploy/scenarios/openloop_g2.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& m = r.manifest;
  EXPECT_EQ(m["scenario"]["gust"]["amplitude_mps"], 2.0);
  EXPECT_EQ(m["scenario"]["controller"]["scheme"], "open_loop");
  EXPECT_TRUE(m["scenario"]["sensors"].contains("noise_std"));  // defaults filled in
  EXPECT_EQ(m["parameters"]["name"], "paper");
  EXPECT_NEAR(m["parameters"]["I_a"].get<double>(), 0.0558004, 1e-7);
  for (const char* k : {"version", "build_type", "host", "start_time", "wall_time_s"}) {
    EXPECT_TRUE(m.contains(k)) << k;
  }
  EXPECT_NE(m["version"], "");
}
