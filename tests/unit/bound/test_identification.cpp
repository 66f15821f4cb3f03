// Eq. 21 against the figures of docs/nmpc.md, "Tightened constraints", and the offline
// identification of wbar.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "gustguard/bound/identification.hpp"

using namespace gustguard::bound;

namespace {
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;
}

TEST(Bound, DeviationBoundReproducesModelMdChecks) {
  // docs/nmpc.md, "Tightened constraints": l = 15, T/N = 10 ms.
  EXPECT_NEAR(deviation_bound(3500.0, 15.0, 0.01) * kRad2Deg, 10.55, 0.005);
  EXPECT_NEAR(deviation_bound(1200.0, 15.0, 0.02) * kRad2Deg, 15.24, 0.005);
  // Closed form, and the small-l tau limit tau^2 / 2.
  const double l = 15.0, tau = 0.07;
  EXPECT_NEAR(deviation_shape(l, tau), (std::exp(l * tau) - 1.0) / (l * l) - tau / l, 1e-15);
  EXPECT_NEAR(deviation_shape(1e-6, 0.1), 0.005, 1e-9);
  EXPECT_NEAR(deviation_shape(0.0, 0.1), 0.005, 1e-15);
  // Accurate on both sides of the series / expm1 switch (l tau = 1e-3), against long double.
  for (double xx : {1e-7, 1e-5, 9.99e-4, 1e-3, 1.001e-3, 0.01, 0.15, 2.25}) {
    // exp(x) - 1 - x = sum_{n >= 2} x^n / n!, summed in long double (no cancellation).
    const long double xl = static_cast<long double>(xx / 15.0) * 15.0L;
    long double term = xl, sum = 0.0L;
    for (int n = 2; n < 40; ++n) {
      term *= xl / n;
      sum += term;
    }
    const long double ref = sum / (15.0L * 15.0L);
    EXPECT_NEAR(deviation_shape(15.0, xx / 15.0), static_cast<double>(ref),
                1e-12 * static_cast<double>(ref))
        << xx;
  }
  EXPECT_EQ(deviation_shape(15.0, 0.0), 0.0);
}

TEST(Bound, IdentificationRecoversAKnownWbarFromSyntheticDeviations) {
  const double l = 15.0, step = 0.01, wbar_true = 1234.5;  // [1/s], [s], [rad/s^2]
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> frac(-1.0, 1.0);
  for (int applied : {1, 15}) {
    std::vector<PitchDeviation> dev;
    for (long tick = 0; tick < 400; ++tick) {
      for (int i = 1; i <= applied; ++i) {
        const double tau = i * step;
        // Every deviation inside the bound wbar_true gives; a few on it (the worst case).
        const double f = (tick == 123 && i == applied) ? -1.0 : 0.999 * frac(rng);
        dev.push_back({tick, i, tau, f * deviation_bound(wbar_true, l, tau)});
      }
    }
    const Identification id = identify_wbar(dev, l);
    EXPECT_NEAR(id.wbar, wbar_true, 1e-9 * wbar_true) << applied;
    EXPECT_EQ(id.worst.tick, 123);
    EXPECT_EQ(id.worst.step, applied);
    EXPECT_EQ(id.used, static_cast<long>(dev.size()));
    // It is the smallest: 0.1 % less and the worst deviation is outside.
    EXPECT_GT(std::fabs(id.worst.deviation), deviation_bound(0.999 * id.wbar, l, id.worst.tau_s));
  }
}

TEST(Bound, CollectorPairsEachPlanWithTheRealPitchOverItsAppliedSteps) {
  // A plan every 15 ticks, applied for 15: predicted alpha_i = 0.01 i, real alpha(tick) = 0.
  DeviationCollector c(0.01, 15);
  std::vector<double> pred(15);
  for (int i = 0; i < 15; ++i) pred[static_cast<size_t>(i)] = 0.01 * (i + 1);
  for (long tick = 0; tick < 45; ++tick) {
    c.add_measurement(tick, 0.0);
    if (tick % 15 == 0) c.add_plan(tick, pred.data(), 15);
  }
  c.add_measurement(45, 0.0);
  const auto& d = c.deviations();
  ASSERT_EQ(d.size(), 45u);  // 3 plans x 15 steps
  for (const PitchDeviation& x : d) {
    EXPECT_EQ(x.tick % 15, 0);
    EXPECT_NEAR(x.tau_s, 0.01 * x.step, 1e-15);
    EXPECT_NEAR(x.deviation, -0.01 * x.step, 1e-15);
  }
  // A plan every tick, applied once: only step 1 is compared.
  DeviationCollector one(0.01, 1);
  for (long tick = 0; tick < 10; ++tick) {
    one.add_measurement(tick, 0.5);
    one.add_plan(tick, pred.data(), 15);
  }
  ASSERT_EQ(one.deviations().size(), 9u);
  for (const PitchDeviation& x : one.deviations()) EXPECT_EQ(x.step, 1);
  EXPECT_THROW(DeviationCollector(0.0, 1), std::invalid_argument);
}
