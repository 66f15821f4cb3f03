// Eq. 21 against the figures of docs/nmpc.md, "Tightened constraints", and the +/-5 deg margin.
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/tightened_bounds.hpp"

namespace gustguard::nmpc {
namespace {

using model::deg2rad;
using model::rad2deg;

constexpr int kN = 15;
constexpr double kStep = 0.01;  // [s] T / N with T = 0.15 s

// The paper's figures: the deviation bound at step i for a wbar, and the pitch bound it leaves,
// 20 deg less the deviation or, where that is tighter, the 5 deg margin.
struct PaperFigure {
  double wbar;           // [rad/s^2]
  int step;              // i of eq. 21
  double deviation_deg;  // [deg] B_a(i) wbar, as the paper gives it
  bool at_margin;        // 20 - deviation is under 5 deg: the margin is the bound
  const char* name;
};

const PaperFigure kPaperFigures[] = {
    {3500.0, 1, 10.55, false, "Wbar3500Step1"},
    {1200.0, 2, 15.24, true, "Wbar1200Step2"}};  // 20 - 15.24 = 4.76 deg, widened to 5 deg

void PrintTo(const PaperFigure& f, std::ostream* os) { *os << f.name; }

class TightenedBound : public ::testing::TestWithParam<PaperFigure> {};

TEST_P(TightenedBound, MatchesThePaper) {
  const PaperFigure& f = GetParam();
  TightenedBounds b(TighteningParams{}, kN, kStep);
  b.update(f.wbar);
  const double deviation_deg = rad2deg(b.deviation(f.step));
  EXPECT_NEAR(deviation_deg, f.deviation_deg, 0.01);
  EXPECT_NEAR(rad2deg(b.hi(f.step)), f.at_margin ? 5.0 : 20.0 - deviation_deg, 1e-12);
  EXPECT_DOUBLE_EQ(b.lo(f.step), -b.hi(f.step));
}

INSTANTIATE_TEST_SUITE_P(, TightenedBound, ::testing::ValuesIn(kPaperFigures),
                         [](const auto& info) { return std::string(info.param.name); });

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
