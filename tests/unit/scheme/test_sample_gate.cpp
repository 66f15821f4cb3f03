// Which samples may act: the writers of the run (WriterGate) and ticks the run can be at
// (TickGate).
#include <gtest/gtest.h>

#include "gustguard/scheme/sample_gate.hpp"

using gustguard::scheme::TickGate;
using gustguard::scheme::WriterGate;
using gustguard::scheme::WriterId;

namespace {
WriterId id(std::uint8_t n) {
  WriterId w{};
  w[15] = n;
  return w;
}
}  // namespace

TEST(WriterGate, TheWriterOfTheStartActsAStrangerLaterIsCountedAndDropped) {
  WriterGate g(1, 0.3);
  std::vector<WriterId> m = {id(1)};
  auto now = [&] { return m; };
  g.matched(m);
  EXPECT_TRUE(g.admits(id(1), 0.0, now));
  m = {id(1), id(9)};  // a stranger joins the domain during the run
  EXPECT_FALSE(g.admits(id(9), 0.1, now));
  EXPECT_TRUE(g.admits(id(1), 0.2, now));
  EXPECT_FALSE(g.admits(id(9), 0.4, now));  // the writer of the run is not silent
  EXPECT_EQ(g.foreign_samples(), 2u);
  EXPECT_FALSE(g.admits(id(5), 0.5, now));  // not even matched
  EXPECT_EQ(g.foreign_samples(), 3u);
}

TEST(WriterGate, TheFirstMatchedWriterWithAValidSampleTakesThePlace) {
  WriterGate g(1, 0.3);
  std::vector<WriterId> m = {id(9), id(1)};  // a stranger matched first, writing nothing valid
  auto now = [&] { return m; };
  g.matched(m);
  EXPECT_TRUE(g.admits(id(1), 0.0, now));
  EXPECT_FALSE(g.admits(id(9), 0.0, now));
  EXPECT_EQ(g.admitted(), 1u);
}

TEST(WriterGate, ARestartedWriterTakesThePlaceOfTheSilentOne) {
  WriterGate g(2, 0.3);  // primary and standby workers
  std::vector<WriterId> m = {id(1), id(2)};
  auto now = [&] { return m; };
  g.matched(m);
  EXPECT_TRUE(g.admits(id(1), 1.0, now));
  EXPECT_TRUE(g.admits(id(2), 1.0, now));
  // 1 is killed at 1.0 s; it stays matched until its lease expires. Its restart, 9, writes at
  // 1.2 s (too soon to tell from a stall) and at 1.5 s.
  m = {id(1), id(2), id(9)};
  EXPECT_TRUE(g.admits(id(2), 1.2, now));
  EXPECT_FALSE(g.admits(id(9), 1.2, now));
  EXPECT_TRUE(g.admits(id(2), 1.5, now));
  EXPECT_TRUE(g.admits(id(9), 1.5, now));
  EXPECT_EQ(g.writers_replaced(), 1u);
  EXPECT_FALSE(g.admits(id(1), 1.6, now));  // its place is gone
  m = {id(2), id(9), id(7)};                // 1's lease expired; 7 is a stranger
  EXPECT_FALSE(g.admits(id(7), 1.7, now));
}

TEST(TickGate, AcceptsTheRunsTicksInOrderAndRejectsTheRest) {
  TickGate g(500, 2);
  EXPECT_EQ(g.offer(0, 0), TickGate::Verdict::kAccepted);
  EXPECT_EQ(g.offer(1, 1), TickGate::Verdict::kAccepted);
  EXPECT_EQ(g.offer(1, 1), TickGate::Verdict::kStale);  // repeated
  EXPECT_EQ(g.offer(0, 2), TickGate::Verdict::kStale);  // old
  EXPECT_EQ(g.offer(90000000000000L, 2), TickGate::Verdict::kOutsideRun);
  EXPECT_EQ(g.offer(-3, 2), TickGate::Verdict::kOutsideRun);
  EXPECT_EQ(g.offer(5, 2), TickGate::Verdict::kFarAhead);  // plausible run, not yet
  EXPECT_EQ(g.offer(4, 2), TickGate::Verdict::kAccepted);
  EXPECT_EQ(g.newest(), 4);
  EXPECT_EQ(g.rejected(), 5u);
  EXPECT_EQ(g.far_ahead(), 1u);
}

TEST(TickGate, WithoutOwnProgressTheNewestAcceptedIsTheReference) {
  TickGate g(5000, 1000);
  EXPECT_EQ(g.offer(4999, -1), TickGate::Verdict::kAccepted);  // a late joiner's first sample
  EXPECT_EQ(g.offer(5000, -1), TickGate::Verdict::kAccepted);
  TickGate h(5000, 1000);
  EXPECT_EQ(h.offer(10, -1), TickGate::Verdict::kAccepted);
  EXPECT_EQ(h.offer(4000, -1), TickGate::Verdict::kFarAhead);
}
