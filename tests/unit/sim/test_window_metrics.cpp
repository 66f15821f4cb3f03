// A run's figures over consecutive windows (sim::WindowMetrics): each window's figures are the
// whole-run figures (compute_metrics) of its rows alone, and the in-process summary carries them.
#include <gtest/gtest.h>

#include <cmath>

#include "gustguard/model/types.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/sim/window_metrics.hpp"

using gustguard::model::deg2rad;
using gustguard::model::kPi;
using gustguard::sim::Trajectory;
using gustguard::sim::WindowMetrics;

namespace {
// A pitch history: a 3 deg, 2.9 Hz oscillation for 25 s, then 0.5 deg after; a gust
// of 4 m/s in each 10 s window's first half second.
double pitch_deg(double t) { return (t < 25.0 ? 3.0 : 0.5) * std::sin(2.0 * kPi * 2.9 * t); }
double gust(double t) { return std::fmod(t, 10.0) < 0.5 ? 4.0 : 0.0; }
}  // namespace

TEST(WindowMetrics, EachWindowHasTheWholeRunFiguresOfItsOwnRows) {
  const double dt = 1e-3;
  WindowMetrics w(10.0, dt, 2.0);
  std::vector<Trajectory> by_window(4);
  for (long i = 0; i <= 32000; ++i) {
    const double t = static_cast<double>(i) * dt;
    w.add(t, deg2rad(pitch_deg(t)), gust(t));
    Trajectory& tr = by_window[static_cast<size_t>(std::floor((t + 0.5 * dt) / 10.0))];
    if (tr.columns.empty()) tr.columns = {"t", "h", "alpha"};
    tr.rows.push_back({t, 0.0, deg2rad(pitch_deg(t))});
  }
  const auto ws = w.windows();
  ASSERT_EQ(ws.size(), 4u);  // 0-10, 10-20, 20-30 and the open 30-32
  for (size_t k = 0; k < ws.size(); ++k) {
    const auto m = gustguard::sim::compute_metrics(by_window[k], 2.0);
    EXPECT_EQ(ws[k].rows, static_cast<long>(by_window[k].rows.size())) << k;
    EXPECT_DOUBLE_EQ(ws[k].peak_pitch_deg, m.peak_pitch_deg) << k;
    EXPECT_DOUBLE_EQ(ws[k].lco_pitch_amplitude_deg, m.lco_pitch_amplitude_deg) << k;
    EXPECT_NEAR(ws[k].lco_rms_amplitude_deg, m.lco_rms_amplitude_deg, 1e-9) << k;
    EXPECT_NEAR(ws[k].time_above_limit_s, m.time_above_limit_s, 1e-9) << k;
    EXPECT_DOUBLE_EQ(ws[k].peak_gust_mps, 4.0) << k;
  }
  EXPECT_EQ(ws[0].rows, 10000);
  EXPECT_EQ(ws[3].rows, 2001);
  EXPECT_NEAR(ws[1].lco_pitch_amplitude_deg, 3.0, 0.01);  // still oscillating
  EXPECT_NEAR(ws[2].lco_pitch_amplitude_deg, 0.5, 0.01);  // the window ends after the drop
  EXPECT_NEAR(ws[3].lco_rms_amplitude_deg, 0.5, 0.01);
  const auto j = w.json();
  EXPECT_DOUBLE_EQ(j["window_s"].get<double>(), 10.0);
  EXPECT_EQ(j["windows"].size(), 4u);
}

TEST(WindowMetrics, AGapStartsTheNextWindowWhereItsRowsResume) {
  WindowMetrics w(1.0, 1e-3, 20.0);
  for (long i = 0; i < 500; ++i) w.add(i * 1e-3, 0.0, 0.0);
  for (long i = 2300; i < 2600; ++i) w.add(i * 1e-3, 0.0, 0.0);  // 0.5-2.3 s lost
  const auto ws = w.windows();
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_EQ(ws[0].rows, 500);
  EXPECT_NEAR(ws[1].t_start_s, 2.3, 1e-12);
  EXPECT_EQ(ws[1].rows, 300);
}
