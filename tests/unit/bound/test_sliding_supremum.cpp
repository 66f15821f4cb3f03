// The online bound's window (eq. 16) against a brute-force supremum, and the offline one (eq. 15).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "gustguard/bound/sliding_supremum.hpp"

using gustguard::bound::SlidingSupremum;
using gustguard::bound::supremum_abs;

namespace {

// max over values with index in (k - window, k], or NaN when there are none.
double brute_force(const std::vector<std::pair<long, double>>& seen, long k, long window) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [j, v] : seen) {
    if (j > k - window && j <= k && std::isfinite(v)) m = std::isnan(m) ? v : std::max(m, v);
  }
  return m;
}

}  // namespace

TEST(Bound, WindowSupremumEqualsBruteForceOverRandomSequences) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (long window : {1L, 2L, 15L, 37L}) {
    for (int pattern = 0; pattern < 4; ++pattern) {
      SlidingSupremum s(window);
      std::vector<std::pair<long, double>> seen;
      long k = 0;
      for (int n = 0; n < 3000; ++n) {
        // Step 1 (every tick), sometimes more (ticks without a residue), sometimes the same
        // index twice.
        const double r = u(rng);
        k +=
            (pattern == 0) ? 1 : (r < 0.1 ? 0 : (r < 0.8 ? 1 : 1 + static_cast<long>(u(rng) * 20)));
        double v;
        switch (pattern) {
          case 1:
            v = 1000.0 - n + u(rng);
            break;  // falling: every value stays in the deque
          case 2:
            v = n + u(rng);
            break;  // rising: the deque holds one value
          default:
            v = std::exp(8.0 * u(rng));
            break;
        }
        if (pattern == 3 && u(rng) < 0.05) v = std::numeric_limits<double>::quiet_NaN();
        s.push(k, v);
        seen.emplace_back(k, v);
        const double expect = brute_force(seen, k, window);
        if (std::isnan(expect)) {
          ASSERT_TRUE(s.empty()) << window << " " << pattern << " " << n;
        } else {
          ASSERT_FALSE(s.empty());
          ASSERT_EQ(s.max(), expect) << window << " " << pattern << " " << n;
        }
        long fill = 0;
        long last = -1;
        for (const auto& [j, vv] : seen) {
          if (j > k - window && std::isfinite(vv) && j != last) ++fill;
          if (j > k - window && std::isfinite(vv)) last = j;
        }
        ASSERT_EQ(s.fill(), fill) << window << " " << pattern << " " << n;
      }
    }
  }
}

TEST(Bound, WindowForgetsAfterItsLengthAndIgnoresNonfiniteAndOldValues) {
  SlidingSupremum s(15);
  EXPECT_TRUE(s.empty());
  EXPECT_TRUE(s.push(0, 220.0));
  for (long k = 1; k < 15; ++k) EXPECT_TRUE(s.push(k, 1.0));
  EXPECT_EQ(s.max(), 220.0);  // index 0 is still inside (14 - 15, 14]
  s.push(15, 1.0);
  EXPECT_EQ(s.max(), 1.0);  // and now it is not
  EXPECT_FALSE(s.push(16, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(s.push(3, 500.0));  // older than the last index
  EXPECT_EQ(s.max(), 1.0);
  s.advance(40);
  EXPECT_TRUE(s.empty());
  EXPECT_THROW(SlidingSupremum(0), std::invalid_argument);
}

TEST(Bound, OfflineSupremumIsTheLargestMagnitudeOverTheRun) {
  EXPECT_EQ(supremum_abs({}), 0.0);
  EXPECT_EQ(supremum_abs({1.0, -7.5, 3.0, std::numeric_limits<double>::quiet_NaN()}), 7.5);
}
