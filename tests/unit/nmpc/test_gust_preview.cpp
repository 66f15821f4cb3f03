// The worker's record of the gust sensor (nmpc::GustPreview) and the prediction law that uses it
// (DisturbanceLaw::kPreview): the previewed gust where the reports reach, the decayed estimate
// beyond, and the decay law alone without a preview.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gustguard/nmpc/disturbance.hpp"
#include "gustguard/nmpc/gust_preview.hpp"

namespace gustguard::nmpc {
namespace {

model::GustMeasurement report(long seq, double lead_s, double g) {
  return {seq, 1e-3 * static_cast<double>(seq), lead_s, g};
}

TEST(GustPreview, CoversFromTheOldestReportToTheNewestPlusItsLead) {
  GustPreview p;
  double g = 0.0;
  EXPECT_FALSE(p.gust_at(0.0, &g));
  EXPECT_TRUE(p.empty());
  for (long seq = 0; seq <= 20; seq += 2) p.add(report(seq, 0.05, 0.1 * seq));
  EXPECT_EQ(p.newest_seq(), 20);
  EXPECT_DOUBLE_EQ(p.reach_s(), 0.07);
  ASSERT_TRUE(p.gust_at(0.05, &g));
  EXPECT_DOUBLE_EQ(g, 0.0);
  ASSERT_TRUE(p.gust_at(0.061, &g));  // between the reports of samples 10 and 12: linear
  EXPECT_NEAR(g, 1.1, 1e-12);
  ASSERT_TRUE(p.gust_at(0.07, &g));
  EXPECT_DOUBLE_EQ(g, 2.0);
  EXPECT_FALSE(p.gust_at(0.0705, &g));  // beyond the newest report's reach
  EXPECT_FALSE(p.gust_at(0.0499, &g));  // before the oldest's
  // An old or repeated report is ignored.
  EXPECT_FALSE(p.add(report(20, 0.05, 9.0)));
  EXPECT_FALSE(p.add(report(4, 0.05, 9.0)));
  ASSERT_TRUE(p.gust_at(0.07, &g));
  EXPECT_DOUBLE_EQ(g, 2.0);
}

TEST(GustPreview, KeepsTheNewestWhenFull) {
  GustPreview p;
  for (long seq = 0; seq < GustPreview::kCapacity + 100; ++seq) p.add(report(seq, 0.0, 1.0));
  double g = 0.0;
  EXPECT_FALSE(p.gust_at(0.0995, &g));  // sample 99 went
  EXPECT_TRUE(p.gust_at(0.1005, &g));
  EXPECT_TRUE(p.gust_at(1e-3 * (GustPreview::kCapacity + 99), &g));
}

TEST(GustPreview, LawCarriesThePreviewWhereItReachesAndTheDecayBeyond) {
  GustPreview p;
  for (long seq = 0; seq <= 200; ++seq) p.add(report(seq, 0.05, 3.0));
  DisturbanceConfig c;
  c.law = DisturbanceLaw::kPreview;
  c.decay_s = 0.02;
  DisturbanceInput d;
  d.w = {0.5, 300.0};
  d.t_s = 0.2;
  d.preview = &p;
  std::vector<model::StepForcing> f;
  ASSERT_TRUE(horizon_forcing(c, d, 15, 0.01, 5, &f));
  ASSERT_EQ(f.size(), 75u);
  // The reports reach 0.25 s: 50 ms of the horizon, intervals 0-4 (the last step's end at the
  // very edge aside).
  for (int k = 0; k < 24; ++k) {
    for (double gm : f[static_cast<size_t>(k)].gust_mps) EXPECT_EQ(gm, 3.0) << k;
    for (const auto& a : f[static_cast<size_t>(k)].accel) EXPECT_EQ(a, Eigen::Vector2d::Zero());
  }
  // Interval 6, step 1 starts at tau = 0.062 s: the decayed estimate, no gust.
  const model::StepForcing& s = f[6 * 5 + 1];
  EXPECT_TRUE(s.has_accel);
  for (double gm : s.gust_mps) EXPECT_EQ(gm, 0.0);
  EXPECT_DOUBLE_EQ(s.accel[0][1], 300.0 * std::exp(-0.062 / 0.02));
  EXPECT_DOUBLE_EQ(s.accel[2][0], 0.5 * std::exp(-0.064 / 0.02));
  // Without a fresh preview: the decay law over the whole horizon.
  d.preview = nullptr;
  DisturbanceConfig decay = c;
  decay.law = DisturbanceLaw::kDecay;
  std::vector<model::StepForcing> fd;
  ASSERT_TRUE(horizon_forcing(c, d, 15, 0.01, 5, &f));
  ASSERT_TRUE(horizon_forcing(decay, d, 15, 0.01, 5, &fd));
  for (size_t k = 0; k < f.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(f[k].accel[static_cast<size_t>(i)], fd[k].accel[static_cast<size_t>(i)]);
      EXPECT_EQ(f[k].gust_mps[static_cast<size_t>(i)], 0.0);
    }
  }
  EXPECT_STREQ(to_string(DisturbanceLaw::kPreview), "preview");
}

}  // namespace
}  // namespace gustguard::nmpc
