// scheme::ClockOffset: the NTP arithmetic on made-up stamps of known delays and offset.
#include <gtest/gtest.h>

#include "gustguard/scheme/clock_offset.hpp"

using gustguard::scheme::ClockOffset;

namespace {

// One exchange with the worker's clock `theta_ns` ahead: the state leaves A at `t1` (A's clock),
// takes `d1` to B, the worker holds it `hold`, the plan takes `d2` back to A [ns].
void exchange(ClockOffset& c, std::uint64_t t1, long long theta_ns, std::uint64_t d1,
              std::uint64_t hold, std::uint64_t d2) {
  const std::uint64_t t2 = t1 + d1 + static_cast<std::uint64_t>(theta_ns);
  const std::uint64_t t3 = t2 + hold;
  const std::uint64_t t4 = t1 + d1 + hold + d2;
  c.exchange(t1, t2, t3, t4);
}

}  // namespace

TEST(ClockOffset, SymmetricDelaysGiveTheOffsetExactly) {
  ClockOffset c;
  EXPECT_FALSE(c.known());
  const std::uint64_t t0 = 1'800'000'000'000'000'000ull;
  exchange(c, t0, -5'000'000, 2'000'000, 7'000'000, 2'000'000);
  ASSERT_TRUE(c.known());
  EXPECT_DOUBLE_EQ(c.offset_ns(), -5'000'000.0);
  EXPECT_DOUBLE_EQ(c.uncertainty_ns(), 2'000'000.0);  // half the 4 ms round trip on the wire
}

TEST(ClockOffset, TheLeastRoundTripOfTheWindowWinsAndTheTruthIsWithinItsUncertainty) {
  ClockOffset c;
  const long long theta = 3'000'000;
  std::uint64_t t = 1'800'000'000'000'000'000ull;
  // Queued exchanges (one way 2 ms plus up to 3 ms of queueing, unequal), one quiet one.
  for (int i = 0; i < 40; ++i, t += 10'000'000)
    exchange(c, t, theta, 2'000'000 + 3'000'000ull * (i % 3), 5'000'000, 2'000'000 + 1'000'000);
  exchange(c, t, theta, 2'000'000, 5'000'000, 2'100'000);
  EXPECT_NEAR(c.offset_ns(), theta, c.uncertainty_ns());
  EXPECT_NEAR(c.offset_ns(), theta - 50'000, 1.0);
  EXPECT_DOUBLE_EQ(c.uncertainty_ns(), 2'050'000.0);
  // 64 later exchanges push the quiet one out of the window.
  for (int i = 0; i < ClockOffset::kWindow; ++i, t += 10'000'000)
    exchange(c, t, theta, 2'000'000, 5'000'000, 4'000'000);
  EXPECT_DOUBLE_EQ(c.uncertainty_ns(), 3'000'000.0);
  EXPECT_DOUBLE_EQ(c.offset_ns(), theta - 1'000'000.0);
  EXPECT_EQ(c.exchanges(), 41 + ClockOffset::kWindow);
}

TEST(ClockOffset, AnImpossibleRoundTripIsDropped) {
  ClockOffset c;
  // t4 before t1 + (t3 - t2): a clock stepped between the stamps.
  c.exchange(1'000'000'000, 1'001'000'000, 1'009'000'000, 1'005'000'000);
  EXPECT_FALSE(c.known());
}
