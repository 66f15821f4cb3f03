// Eq. 21 against the figures of docs/nmpc.md, "Tightened constraints", and the +/-5 deg margin.
#include <gtest/gtest.h>

#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/tightened_bounds.hpp"

namespace gustguard::nmpc {
namespace {

using model::deg2rad;
using model::rad2deg;

constexpr int kN = 15;
constexpr double kStep = 0.01;  // [s] T / N with T = 0.15 s

TEST(Nmpc, TightenedBoundMatchesPaperAtWbar3500Step1) {
  TightenedBounds b(TighteningParams{}, kN, kStep);
  b.update(3500.0);
  EXPECT_NEAR(rad2deg(b.deviation(1)), 10.55, 0.01);
  EXPECT_NEAR(rad2deg(b.hi(1)), 20.0 - rad2deg(b.deviation(1)), 1e-12);
  EXPECT_DOUBLE_EQ(b.lo(1), -b.hi(1));
}

TEST(Nmpc, TightenedBoundMatchesPaperAtWbar1200Step2) {
  TightenedBounds b(TighteningParams{}, kN, kStep);
  b.update(1200.0);
  EXPECT_NEAR(rad2deg(b.deviation(2)), 15.24, 0.01);
  // 20 - 15.24 = 4.76 deg, which the margin widens to 5 deg.
  EXPECT_NEAR(rad2deg(b.hi(2)), 5.0, 1e-12);
  EXPECT_NEAR(rad2deg(b.lo(2)), -5.0, 1e-12);
}

TEST(Nmpc, ZeroWbarGivesTheNominal20Deg) {
  TightenedBounds b(TighteningParams{}, kN, kStep);
  b.update(0.0);
  for (int i = 1; i <= kN; ++i) {
    EXPECT_DOUBLE_EQ(b.deviation(i), 0.0);
    EXPECT_NEAR(b.hi(i), deg2rad(20.0), 1e-15);
    EXPECT_NEAR(b.lo(i), -deg2rad(20.0), 1e-15);
  }
}

TEST(Nmpc, MarginIsNeverTighterThan5Deg) {
  TightenedBounds b(TighteningParams{}, kN, kStep);
  for (double w : {1.0, 10.0, 100.0, 220.0, 1200.0, 1260.0, 3500.0, 1e4, 1e5, 1e6}) {
    b.update(w);
    for (int i = 1; i <= kN; ++i) {
      EXPECT_GE(b.hi(i), deg2rad(5.0) - 1e-15) << "wbar " << w << " step " << i;
      EXPECT_LE(b.lo(i), -deg2rad(5.0) + 1e-15) << "wbar " << w << " step " << i;
      EXPECT_LE(b.hi(i), deg2rad(20.0) + 1e-15);
      // The bound only shrinks further ahead (B_a grows with tau).
      if (i > 1) {
        EXPECT_LE(b.hi(i), b.hi(i - 1));
      }
    }
  }
  // A large bound reaches the margin from the first step.
  b.update(1e6);
  EXPECT_NEAR(rad2deg(b.hi(1)), 5.0, 1e-12);
}

}  // namespace
}  // namespace gustguard::nmpc
