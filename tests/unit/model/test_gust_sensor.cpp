// The gust sensor ahead of the wing (model::GustSensor): it reports the gust lead_s before it
// reaches the wing, through its first-order lag, with seeded noise, at its rate.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gustguard/model/gust_sensor.hpp"

namespace gustguard::model {
namespace {

constexpr double kDt = 0.001;  // [s]

std::vector<GustMeasurement> reports(const GustSensorConfig& c, const Gust& g, long n) {
  GustSensor s(c, g, kDt);
  std::vector<GustMeasurement> out;
  for (long seq = 0; seq < n; ++seq) {
    s.step(seq, [&](const GustMeasurement& m) { out.push_back(m); });
  }
  return out;
}

TEST(GustSensor, ReportsTheGustLeadSecondsBeforeItReachesTheWing) {
  const Gust g{4.0, 2.0, 0.2};
  GustSensorConfig c;
  c.lead_s = 0.04;
  GustSensor s(c, g, kDt);
  // It was on before the run: the first step gives the 40 reports before time 0 as well.
  std::vector<GustMeasurement> first;
  s.step(0, [&](const GustMeasurement& m) { first.push_back(m); });
  ASSERT_EQ(first.size(), 41u);
  EXPECT_EQ(first.front().seq, -40);
  EXPECT_EQ(first.back().seq, 0);
  const auto r = reports(c, g, 800);
  ASSERT_EQ(r.size(), 840u);
  for (size_t i = 0; i < r.size(); ++i) {
    const GustMeasurement& m = r[i];
    EXPECT_EQ(m.seq, static_cast<long>(i) - 40);
    EXPECT_EQ(m.lead_s, 0.04);
    EXPECT_DOUBLE_EQ(m.t_s, m.seq * kDt);
    EXPECT_DOUBLE_EQ(m.gust_mps, g.velocity(m.t_s + 0.04)) << m.seq;
  }
  // The gust starts at 0.2 s at the wing: the sensor sees it from 0.16 s.
  EXPECT_EQ(r[40 + 160].gust_mps, 0.0);
  EXPECT_GT(r[40 + 170].gust_mps, 0.0);
}

TEST(GustSensor, FirstOrderLagDelaysARampByItsTimeConstant) {
  // A gust long and slow enough to be a step at the start: 0.5 Hz, the sensor at 200 Hz.
  const Gust g{4.0, 0.05, 0.01};
  GustSensorConfig c;
  c.bandwidth_hz = 200.0 / (2.0 * kPi);  // T = 5 ms
  GustSensor lagged(c, g, kDt);
  GustSensorConfig raw;
  GustSensor exact(raw, g, kDt);
  double y = 0.0, u = 0.0;
  for (long seq = 0; seq <= 400; ++seq) {
    lagged.step(seq, [&](const GustMeasurement& m) { y = m.gust_mps; });
    exact.step(seq, [&](const GustMeasurement& m) { u = m.gust_mps; });
  }
  // A ramp through the lag, settled, is the ramp dt / (1 - exp(-dt / T)) - dt = 4.52 ms later
  // (T less half a sample: each sample's update takes in that sample's gust), less T^2 / t for
  // the 1-cos's curvature here.
  const double slope = (g.velocity(0.401) - g.velocity(0.399)) / 0.002;  // [m/s^2]
  const double expect = kDt / (1.0 - std::exp(-kDt / 0.005)) - kDt - 0.005 * 0.005 / 0.39;
  EXPECT_NEAR((u - y) / slope, expect, 1e-4);
}

TEST(GustSensor, NoiseIsSeededAndOfTheGivenSize) {
  const Gust g{4.0, 2.0, 10.0};  // no gust in the first 10 s: the reports are the noise
  GustSensorConfig c;
  c.noise_std_mps = 0.2;
  c.seed = 7;
  const auto a = reports(c, g, 9000), b = reports(c, g, 9000);
  c.seed = 8;
  const auto other = reports(c, g, 9000);
  double ss = 0.0;
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].gust_mps, b[i].gust_mps);
    ss += a[i].gust_mps * a[i].gust_mps;
  }
  EXPECT_NE(a[5].gust_mps, other[5].gust_mps);
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(a.size())), 0.2, 0.005);
}

TEST(GustSensor, ReportsAtItsRateAndNotInAnOutage) {
  const Gust g{4.0, 2.0, 0.0};
  GustSensorConfig c;
  c.period_samples = 4;  // 250 Hz
  c.outage_start_s = 0.1;
  c.outage_s = 0.05;
  c.noise_std_mps = 0.1;
  const auto r = reports(c, g, 400);
  // 100 reports less the 13 of [0.1, 0.15) s (samples 100, 104, ..., 148).
  ASSERT_EQ(r.size(), 87u);
  for (const GustMeasurement& m : r) {
    EXPECT_EQ(m.seq % 4, 0);
    EXPECT_FALSE(m.t_s >= 0.1 && m.t_s < 0.15) << m.seq;
  }
  // The noise of a report does not depend on the rate: every sample draws.
  GustSensorConfig every = c;
  every.period_samples = 1;
  every.outage_s = 0.0;
  const auto all = reports(every, g, 400);
  // Reports 0 .. 96 (25), then 152 .. 196 (12): index 37 is sample 200.
  ASSERT_EQ(r[37].seq, 200);
  EXPECT_EQ(r[37].gust_mps, all[200].gust_mps);
}

// What a reader waits for before it solves from sample seq (the worker in lockstep): the newest
// sample the sensor reports on through seq, the same as the reports step() gives.
TEST(GustSensor, NewestReportThroughIsTheNewestReportStepGives) {
  const Gust g{4.0, 2.0, 0.0};
  GustSensorConfig c;
  c.lead_s = 0.0125;
  c.period_samples = 4;
  c.outage_start_s = 0.1;
  c.outage_s = 0.05;
  GustSensor s(c, g, kDt);
  const GustSensor fresh(c, g, kDt);
  long newest = fresh.first_sample() - 1;
  EXPECT_EQ(fresh.first_sample(), -13);
  for (long seq = 0; seq < 300; ++seq) {
    s.step(seq, [&](const GustMeasurement& m) { newest = m.seq; });
    ASSERT_EQ(fresh.newest_report_through(seq), newest) << "seq " << seq;
  }
  EXPECT_EQ(fresh.newest_report_through(120), 96);       // the outage [100, 150) reports nothing
  EXPECT_EQ(fresh.newest_report_through(-13), -13 - 1);  // -13 is off the period: none yet
  EXPECT_EQ(fresh.newest_report_through(-12), -12);
}

}  // namespace
}  // namespace gustguard::model
