// Every closed-loop scheme in gustguard-sim on its G = 4 m/s scenario: the LCO goes, and the
// run reports what the issues ask of it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "run_helpers.hpp"

using gg_test::run_sim;
using gg_test::source_path;
using gg_test::TempDir;

namespace {

// Column `name` of a trajectory.csv as numbers.
std::vector<double> column(const std::filesystem::path& csv, const std::string& name) {
  std::istringstream in(gg_test::read_file(csv));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream h(line);
  int idx = -1, i = 0;
  while (std::getline(h, cell, ',')) {
    if (cell == name) idx = i;
    ++i;
  }
  std::vector<double> v;
  if (idx < 0) return v;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    for (int j = 0; j <= idx; ++j) std::getline(r, cell, ',');
    v.push_back(std::stod(cell));
  }
  return v;
}

}  // namespace

TEST(Nmpc, NominalAt100HzRemovesTheLco) {
  TempDir tmp("cl_nmpc");
  const auto r = run_sim(source_path("deploy/scenarios/nmpc_100hz_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.5);
  EXPECT_EQ(r.summary["nmpc"]["failures"], 0);
  EXPECT_EQ(r.summary["nmpc"]["solves"], 501);
  // The 100 Hz columns hold their tick's value over the tick's ten rows.
  const auto pred = column(r.dir / "trajectory.csv", "alpha_pred_1");
  const auto solve = column(r.dir / "trajectory.csv", "solve_ms");
  ASSERT_EQ(pred.size(), 5001u);
  for (size_t i = 0; i + 1 < pred.size(); ++i) {
    if ((i + 1) % 10 != 0) {
      EXPECT_EQ(pred[i], pred[i + 1]) << i;
    }
  }
  EXPECT_GT(solve[0], 0.0);
}

TEST(Nmpc, PlanAppliedOver15TicksSolvesEvery150ms) {
  TempDir tmp("cl_nmpc15");
  const auto r = run_sim(source_path("deploy/scenarios/nmpc_6p67hz_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary["nmpc"]["solves"], 34);  // ticks 0, 15, ..., 495
  const auto age = column(r.dir / "trajectory.csv", "plan_age");
  EXPECT_EQ(age[0], 0.0);
  EXPECT_EQ(age[140], 14.0);  // tick 14 uses the plan of tick 0, 14 steps on
  EXPECT_EQ(age[150], 0.0);
}

TEST(Nmpc, RobustRemovesTheLco) {
  TempDir tmp("cl_robust");
  const auto r = run_sim(source_path("deploy/scenarios/robust_nmpc_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.5);
  EXPECT_EQ(r.summary["nmpc"]["failures"], 0);
  const auto w = column(r.dir / "trajectory.csv", "wbar_used");
  EXPECT_EQ(w[100], 1200.0);
}

TEST(Indi, OfflineBoundRemovesTheLcoAndReports) {
  TempDir tmp("cl_indi");
  const auto r =
      run_sim(source_path("deploy/scenarios/indi_robust_nmpc_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.5);
  for (const char* k : {"residue_alpha_sup", "wbar_online_mean", "wbar_online_max",
                        "command_saturation_share", "time_above_20deg_s"}) {
    EXPECT_TRUE(r.summary.contains(k)) << k;
  }
  EXPECT_GT(r.summary["residue_alpha_sup"].get<double>(), 0.0);
  const double share = r.summary["command_saturation_share"];
  EXPECT_GE(share, 0.0);
  EXPECT_LE(share, 1.0);
  const auto beta_c = column(r.dir / "trajectory.csv", "beta_c");
  for (double b : beta_c) EXPECT_LE(std::fabs(b), 10.0 * M_PI / 180.0 + 1e-12);
}

TEST(Indi, OnlineBoundRemovesTheLcoAndFeedsTheTightening) {
  TempDir tmp("cl_indi_online");
  const auto r =
      run_sim(source_path("deploy/scenarios/indi_robust_nmpc_online_g4.yaml"), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(r.summary["lco_pitch_amplitude_deg"].get<double>(), 0.5);
  const double mean = r.summary["wbar_online_mean"], mx = r.summary["wbar_online_max"];
  EXPECT_GT(mx, 0.0);
  EXPECT_LE(mean, mx);
  // The bound published on tick k is the one tick k+1 solves with.
  const auto used = column(r.dir / "trajectory.csv", "wbar_used");
  const auto out = column(r.dir / "trajectory.csv", "wbar_online");
  for (size_t k = 1; k < 400; ++k) EXPECT_EQ(used[10 * k], out[10 * (k - 1)]) << k;
}

TEST(Scheme, PitchDamperExampleRunsAndIsValidated) {
  TempDir tmp("cl_damper");
  const auto path = tmp.path() / "damper.yaml";
  std::ofstream(path)
      << "duration_s: 2\ngust: {amplitude_mps: 2}\ncontroller:\n  scheme: pitch_damper\n"
         "  pitch_damper: {k_alpha: 0.4, k_alphadot: 0.02}\n";
  const auto r = run_sim(path.string(), tmp.path() / "run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.manifest["scenario"]["controller"]["pitch_damper"]["k_alpha"], 0.4);
  std::ofstream(path) << "duration_s: 2\ncontroller:\n  scheme: pitch_damper\n"
                         "  pitch_damper: {k_alpha: -1}\n";
  const auto bad = run_sim(path.string(), tmp.path() / "run2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("controller.pitch_damper.k_alpha"), std::string::npos) << bad.output;
}

// A plant that is not its model (docs/results.md, "Robustness to model error"): a flap half as
// effective and a spring 20 % softer than modelled. The paper's INDI-coupled scheme keeps an LCO
// there; with the online model correction it removes it, and on the paper's own plant the
// correction changes the headline run by little.
TEST(Indi, ModelCorrectionHoldsAWeakFlapAndASoftSpring) {
  TempDir tmp("cl_indi_corrected");
  const std::string plant =
      "plant:\n  parameter_overrides:\n    c_mb: -0.3175\n    c_lb: 1.679\n"
      "    k_a: [2.256, -22.1, 1315.5, -8580, 17289.7]\n";
  auto with_plant = [&](const std::string& base, const std::string& name) {
    const auto p = tmp.path() / (name + ".yaml");
    std::ofstream(p) << gg_test::read_file(source_path("deploy/scenarios/" + base + ".yaml"))
                     << plant;
    return p.string();
  };
  const auto paper = run_sim(with_plant("indi_robust_nmpc_online_g4", "paper"), tmp.path() / "p");
  const auto corr =
      run_sim(with_plant("indi_robust_nmpc_corrected_g4", "corrected"), tmp.path() / "c");
  ASSERT_EQ(paper.exit_code, 0) << paper.output;
  ASSERT_EQ(corr.exit_code, 0) << corr.output;
  EXPECT_GT(paper.summary["lco_pitch_amplitude_deg"].get<double>(), 1.0);
  EXPECT_LT(corr.summary["lco_pitch_amplitude_deg"].get<double>(), 0.05);
  // The manifest holds both parameter sets.
  EXPECT_DOUBLE_EQ(corr.manifest["parameters"]["c_mb"].get<double>(), -0.635);
  EXPECT_DOUBLE_EQ(corr.manifest["plant_parameters"]["c_mb"].get<double>(), -0.3175);

  const auto nominal =
      run_sim(source_path("deploy/scenarios/indi_robust_nmpc_corrected_g4.yaml"), tmp.path() / "n");
  ASSERT_EQ(nominal.exit_code, 0) << nominal.output;
  EXPECT_LT(nominal.summary["lco_pitch_amplitude_deg"].get<double>(), 0.05);
  EXPECT_NEAR(nominal.summary["peak_pitch_deg"].get<double>(), 22.75, 0.1);
}
