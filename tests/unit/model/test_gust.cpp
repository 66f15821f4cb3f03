#include <gtest/gtest.h>

#include <cmath>

#include "gustguard/model/gust.hpp"

using gustguard::model::Gust;
using gustguard::model::kPi;

TEST(Gust, OneMinusCosineShape) {
  const Gust g{4.0, 2.0, 0.3};
  EXPECT_DOUBLE_EQ(g.velocity(0.3), 0.0);
  EXPECT_NEAR(g.velocity(0.3 + 0.25), 4.0, 1e-12);  // peak at half the period
  for (double tau = 0.0; tau <= 0.5; tau += 0.01) {
    EXPECT_NEAR(g.velocity(0.3 + tau), 2.0 * (1.0 - std::cos(2.0 * kPi * 2.0 * tau)), 1e-12);
  }
  EXPECT_NEAR(g.velocity(0.3 + 0.125), g.velocity(0.3 + 0.375), 1e-12);  // symmetric
}

TEST(Gust, ZeroOutsideItsWindow) {
  const Gust g{4.0, 2.0, 0.3};
  EXPECT_EQ(g.velocity(0.0), 0.0);
  EXPECT_EQ(g.velocity(0.2999), 0.0);
  EXPECT_EQ(g.velocity(0.8001), 0.0);
  EXPECT_EQ(g.velocity(10.0), 0.0);
  EXPECT_NEAR(g.end_s(), 0.8, 1e-15);
}

TEST(Gust, RepeatsOnItsPeriodAndStopsAfterItsCount) {
  Gust g{4.0, 2.0, 0.3};
  g.repeat_s = 2.0;
  g.repeat_count = 3;
  for (double tau = 0.0; tau <= 0.5; tau += 0.01) {
    // Each gust is the first one, moved by whole periods (to rounding in the time).
    EXPECT_NEAR(g.velocity(2.3 + tau), g.velocity(0.3 + tau), 1e-9);
    EXPECT_NEAR(g.velocity(4.3 + tau), g.velocity(0.3 + tau), 1e-9);
    EXPECT_EQ(g.velocity(6.3 + tau), 0.0);  // a fourth would be past the count
  }
  EXPECT_EQ(g.velocity(1.5), 0.0);  // nothing between the gusts
  EXPECT_NEAR(g.velocity(2.55), 4.0, 1e-9);
  EXPECT_NEAR(g.end_s(), 4.8, 1e-12);
  g.repeat_count = 0;  // no end
  EXPECT_NEAR(g.velocity(2000.55), 4.0, 1e-6);
  EXPECT_TRUE(std::isinf(g.end_s()));
}
