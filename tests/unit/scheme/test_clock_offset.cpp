// scheme::ClockOffset: the NTP arithmetic on made-up stamps of known delays and offset;
// scheme::correct_hops: the hops between two hosts' clocks moved onto the plant's host's.
#include <gtest/gtest.h>

#include "gustguard/scheme/clock_offset.hpp"
#include "gustguard/scheme/clock_offset_hops.hpp"

using gustguard::scheme::ClockOffset;
using gustguard::scheme::correct_hops;
using gustguard::scheme::WorkerClock;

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

namespace {

// A run's latency_ms as sim::rebuild_run writes it [ms].
nlohmann::json hops(double state_plan, double plan_cmd, double state_cmd, long n = 400) {
  auto h = [n](double median) {
    return nlohmann::json{
        {"median", median}, {"p99", median + 4.0}, {"max", median + 9.0}, {"n", n}};
  };
  return {{"state_to_plan", h(state_plan)},
          {"state_to_command", h(state_cmd)},
          {"plan_to_command", h(plan_cmd)}};
}

}  // namespace

TEST(ClockOffsetHops, TheWorkersStampsGoOntoThePlantsHostsClock) {
  // The worker's clock 5 ms behind: its plan stamps read 5 ms early. A plan published 7.07 ms
  // after its state reads 2.07 ms; indi's command 3 ms after the plan reads 8 ms.
  const auto c = correct_hops(hops(2.07, 8.0, 0.17), {{"nmpc", -4.9, 2.2, 395}});
  const auto& sp = c.latency_ms["state_to_plan"];
  EXPECT_DOUBLE_EQ(sp["median"].get<double>(), 2.07 + 4.9);
  EXPECT_DOUBLE_EQ(sp["p99"].get<double>(), 6.07 + 4.9);
  EXPECT_DOUBLE_EQ(sp["max"].get<double>(), 11.07 + 4.9);
  EXPECT_DOUBLE_EQ(sp["clock_correction_ms"].get<double>(), 4.9);
  EXPECT_DOUBLE_EQ(sp["uncorrected"]["median"].get<double>(), 2.07);
  EXPECT_EQ(sp["n"], 400);
  const auto& pc = c.latency_ms["plan_to_command"];
  EXPECT_DOUBLE_EQ(pc["median"].get<double>(), 8.0 - 4.9);
  EXPECT_DOUBLE_EQ(pc["clock_correction_ms"].get<double>(), -4.9);
  EXPECT_DOUBLE_EQ(pc["uncorrected"]["p99"].get<double>(), 12.0);
  // Plant to indi: one host, one clock.
  EXPECT_EQ(c.latency_ms["state_to_command"], hops(2.07, 8.0, 0.17)["state_to_command"]);
  EXPECT_DOUBLE_EQ(c.clock_offset["offset_ms"].get<double>(), -4.9);
  EXPECT_DOUBLE_EQ(c.clock_offset["uncertainty_ms"].get<double>(), 2.2);
  EXPECT_EQ(c.clock_offset["exchanges"], 395);
  EXPECT_EQ(c.clock_offset["measured_by"], "nmpc");
  EXPECT_EQ(c.clock_offset["hops_corrected"],
            (nlohmann::json::array({"state_to_plan", "plan_to_command"})));
}

TEST(ClockOffsetHops, NothingMeasuredLeavesTheHopsAsTheyAre) {
  const auto raw = hops(9.4, 10.7, 0.17);
  for (const auto& workers :
       {std::vector<WorkerClock>{}, std::vector<WorkerClock>{{"nmpc", 0.0, 0.0, 0}}}) {
    const auto c = correct_hops(raw, workers);
    EXPECT_EQ(c.latency_ms, raw);
    EXPECT_TRUE(c.clock_offset["hops_corrected"].empty());
    EXPECT_EQ(c.clock_offset["exchanges"], 0);
    EXPECT_NE(c.clock_offset["why"].get<std::string>().find("not measured"), std::string::npos);
  }
  // A hop with no samples (open loop) keeps its zeros.
  const auto c = correct_hops(hops(0.0, 0.0, 0.0, 0), {{"nmpc", 3.0, 1.0, 100}});
  EXPECT_EQ(c.latency_ms, hops(0.0, 0.0, 0.0, 0));
  EXPECT_TRUE(c.clock_offset["hops_corrected"].empty());
}

TEST(ClockOffsetHops, TheStandbysOffsetWhenThePrimaryMeasuredNoneAndNoneWhenTheyDisagree) {
  // The primary died before a plan came back: the standby's (same host) is used.
  auto c = correct_hops(hops(2.0, 8.0, 0.2), {{"nmpc", 0.0, 0.0, 0}, {"standby", -5.0, 2.0, 80}});
  EXPECT_EQ(c.clock_offset["measured_by"], "standby");
  EXPECT_DOUBLE_EQ(c.latency_ms["state_to_plan"]["median"].get<double>(), 7.0);
  // Both measured, within their uncertainties of each other: the primary's.
  c = correct_hops(hops(2.0, 8.0, 0.2), {{"nmpc", -4.0, 2.0, 80}, {"standby", -5.0, 2.0, 80}});
  EXPECT_EQ(c.clock_offset["measured_by"], "nmpc");
  EXPECT_DOUBLE_EQ(c.latency_ms["state_to_plan"]["median"].get<double>(), 6.0);
  // Workers on hosts whose clocks differ: the hops mix both, no one shift is right.
  c = correct_hops(hops(2.0, 8.0, 0.2), {{"nmpc", 20.0, 2.0, 80}, {"standby", -5.0, 2.0, 80}});
  EXPECT_EQ(c.latency_ms, hops(2.0, 8.0, 0.2));
  EXPECT_TRUE(c.clock_offset["hops_corrected"].empty());
  EXPECT_NE(c.clock_offset["why"].get<std::string>().find("differ"), std::string::npos);
}
