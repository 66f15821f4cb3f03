#include "trajectory_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "system_helpers.hpp"

namespace gg_system {

void expect_same_trajectory(const fs::path& ref_csv, const fs::path& got_csv,
                            const std::string& what) {
  const Csv ref = read_csv(ref_csv);
  const Csv got = read_csv(got_csv);
  ASSERT_GT(ref.rows.size(), 0u) << ref_csv;
  ASSERT_EQ(got.rows.size(), ref.rows.size()) << got_csv << " against " << ref_csv;
  ASSERT_EQ(got.columns, ref.columns);
  const auto a_ref = ref.column("alpha"), a_got = got.column("alpha");
  const auto t_ref = ref.column("t");
  double worst = 0.0;
  size_t at = 0;
  for (size_t i = 0; i < a_ref.size(); ++i) {
    const double d = std::fabs(a_got[i] - a_ref[i]);
    if (!(d <= worst)) {
      worst = d;
      at = i;
    }
  }
  EXPECT_LE(worst, kAlphaTolerance) << "max |dalpha| " << worst << " rad at t = " << t_ref[at];
  long differ = 0;
  std::string first;
  // Row by row, so that the first cell named is where the runs part.
  for (size_t i = 0; i < ref.rows.size(); ++i) {
    for (size_t c = 0; c < ref.columns.size(); ++c) {
      if (ref.columns[c] == "solve_ms") continue;
      const double a = ref.rows[i].at(c), b = got.rows[i].at(c);
      if (a == b || (std::isnan(a) && std::isnan(b))) continue;
      if (differ++ == 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf, ", row %zu: %.17g (reference) against %.17g", i, a, b);
        first = ref.columns[c] + buf;
      }
    }
  }
  EXPECT_EQ(differ, 0) << differ << " cells differ; first: " << first;
  std::printf("[ %s ] max |dalpha| = %.3g rad over %zu samples\n", what.c_str(), worst,
              a_ref.size());
}

}  // namespace gg_system
