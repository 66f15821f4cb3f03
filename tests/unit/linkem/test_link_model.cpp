// The link emulator's decisions (libs/linkem), without packets: delay and jitter bounds, order,
// loss rate, seeding, cuts, the histogram's quantiles, the netem command lines.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "gustguard/linkem/link_model.hpp"
#include "gustguard/linkem/netem.hpp"

using namespace gustguard::linkem;

namespace {
constexpr std::int64_t kMs = 1'000'000;  // [ns]

LinkConfig config(double delay_ms, double jitter_ms, double loss_pct, bool reorder = false) {
  LinkConfig c;
  c.delay_ms = delay_ms;
  c.jitter_ms = jitter_ms;
  c.loss_pct = loss_pct;
  c.reorder = reorder;
  c.seed = 7;
  return c;
}
}  // namespace

TEST(LinkModel, DelayWithoutJitterIsExact) {
  LinkModel m(config(5.0, 0.0, 0.0));
  for (int i = 0; i < 100; ++i) {
    const Decision d = m.decide(Direction::kAtoB, i * kMs, false);
    ASSERT_EQ(d.fate, Fate::kHold);
    EXPECT_EQ(d.release_ns, i * kMs + 5 * kMs);
  }
}

TEST(LinkModel, JitterStaysInItsBoundsAndKeepsOrderUnlessAllowedToReorder) {
  for (bool reorder : {false, true}) {
    LinkModel m(config(10.0, 4.0, 0.0, reorder));
    std::int64_t last = 0, lo = INT64_MAX, hi = 0;
    bool reordered = false;
    for (int i = 0; i < 5000; ++i) {
      const std::int64_t now = i * 100'000;  // a packet every 0.1 ms
      const Decision d = m.decide(Direction::kAtoB, now, false);
      ASSERT_EQ(d.fate, Fate::kHold);
      const std::int64_t delay = d.release_ns - now;
      lo = std::min(lo, delay);
      hi = std::max(hi, delay);
      EXPECT_GE(delay, 6 * kMs);  // never earlier than delay - jitter
      if (reorder) {
        EXPECT_LE(delay, 14 * kMs);
      }
      if (d.release_ns < last) reordered = true;
      last = std::max(last, d.release_ns);
    }
    EXPECT_EQ(reordered, reorder) << "reorder " << reorder;
    if (reorder) {  // the whole range is used
      EXPECT_LT(lo, 6 * kMs + kMs / 10);
      EXPECT_GT(hi, 14 * kMs - kMs / 10);
    }
  }
}

TEST(LinkModel, DirectionsAreIndependentAndOnlyEmulatedOnesAreTouched) {
  LinkConfig c = config(20.0, 0.0, 0.0);
  c.emulate[static_cast<int>(Direction::kBtoA)] = false;
  LinkModel m(c);
  EXPECT_EQ(m.decide(Direction::kBtoA, 0, false).fate, Fate::kPass);
  EXPECT_EQ(m.decide(Direction::kBtoA, 0, true).fate, Fate::kPass);  // a cut is a_to_b only
  EXPECT_EQ(m.decide(Direction::kAtoB, 0, false).release_ns, 20 * kMs);
}

TEST(LinkModel, LossRateOverManyPacketsIsThePercentage) {
  for (double pct : {0.0, 5.0, 30.0, 100.0}) {
    LinkModel m(config(1.0, 0.0, pct));
    const int n = 100'000;
    int dropped = 0;
    for (int i = 0; i < n; ++i)
      dropped += m.decide(Direction::kAtoB, i, false).fate == Fate::kDrop ? 1 : 0;
    const double p = pct / 100.0, sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(dropped, n * p, 5 * sigma + 0.5) << pct << " %";
  }
}

TEST(LinkModel, TheSameSeedGivesTheSameSequenceAndACutDoesNotShiftIt) {
  LinkModel a(config(10.0, 3.0, 20.0)), b(config(10.0, 3.0, 20.0));
  LinkConfig other = config(10.0, 3.0, 20.0);
  other.seed = 8;
  LinkModel c(other);
  bool differs = false;
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t now = i * kMs;
    const Decision da = a.decide(Direction::kAtoB, now, false);
    // b is cut for packets 500..599: those are cut, every other packet fares as in a.
    const bool cut = i >= 500 && i < 600;
    const Decision db = b.decide(Direction::kAtoB, now, cut);
    if (cut) {
      EXPECT_EQ(db.fate, Fate::kCut);
    } else if (i > 700) {  // past the cut, with packets 1 ms apart, in-order clamping has settled
      EXPECT_EQ(db.fate, da.fate) << i;
      EXPECT_EQ(db.release_ns, da.release_ns) << i;
    }
    const Decision dc = c.decide(Direction::kAtoB, now, false);
    if (dc.fate != da.fate || dc.release_ns != da.release_ns) differs = true;
  }
  EXPECT_TRUE(differs);
}

TEST(LinkModel, BadConfigIsRefusedNamingTheField) {
  auto msg = [](LinkConfig c) {
    try {
      validate(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(config(-1.0, 0.0, 0.0)).find("delay_ms"), std::string::npos);
  EXPECT_NE(msg(config(1.0, NAN, 0.0)).find("jitter_ms"), std::string::npos);
  EXPECT_NE(msg(config(1.0, 0.0, 100.5)).find("loss_pct"), std::string::npos);
  LinkConfig none = config(1.0, 0.0, 0.0);
  none.emulate[0] = none.emulate[1] = false;
  EXPECT_NE(msg(none).find("direction"), std::string::npos);
  EXPECT_EQ(msg(config(0.0, 0.0, 0.0)), "");
}

TEST(HoldQueue, ReleasesByReleaseTimeThenArrival) {
  HoldQueue q;
  q.push(30, 1, Direction::kAtoB, 0);
  q.push(10, 2, Direction::kBtoA, 1);
  q.push(10, 3, Direction::kAtoB, 2);
  q.push(20, 4, Direction::kAtoB, 3);
  EXPECT_EQ(*q.next_release(), 10);
  EXPECT_TRUE(q.pop_due(9).empty());
  const auto due = q.pop_due(20);
  ASSERT_EQ(due.size(), 3u);
  EXPECT_EQ(due[0].id, 2u);
  EXPECT_EQ(due[1].id, 3u);
  EXPECT_EQ(due[2].id, 4u);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.pop_all().front().id, 1u);
  EXPECT_FALSE(q.next_release().has_value());
}

TEST(CutControl, WindowsManualCutsAndTheFile) {
  CutControl c;
  add_cut_spec(&c, "1.0:0.2", 0);
  EXPECT_FALSE(c.active(999 * kMs));
  EXPECT_TRUE(c.active(1000 * kMs));
  EXPECT_TRUE(c.active(1199 * kMs));
  EXPECT_FALSE(c.active(1200 * kMs));
  EXPECT_EQ(*c.next_change(0), 1000 * kMs);
  EXPECT_EQ(*c.next_change(1000 * kMs), 1200 * kMs);
  c.cut(2000 * kMs, 300 * kMs);  // a timed manual cut
  EXPECT_TRUE(c.active(2299 * kMs));
  EXPECT_FALSE(c.active(2300 * kMs));
  EXPECT_EQ(*c.next_change(2000 * kMs), 2300 * kMs);
  c.cut(3000 * kMs);  // until restored
  EXPECT_TRUE(c.active(99'000 * kMs));
  c.restore();
  EXPECT_FALSE(c.active(99'000 * kMs));
  c.set_file_present(true);
  EXPECT_TRUE(c.active(99'000 * kMs));
  for (const char* bad : {"1.0", "x:0.2", "1.0:0", "-1:0.2", "1.0:0.2s"}) {
    EXPECT_THROW(add_cut_spec(&c, bad, 0), std::invalid_argument) << bad;
  }
}

TEST(Histogram, QuantilesAtItsResolution) {
  Histogram h(10, 1000);
  EXPECT_EQ(h.quantile(0.5), 0);
  for (int i = 1; i <= 100; ++i) h.add(i * 5);  // 5 .. 500
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.max(), 500);
  EXPECT_NEAR(h.quantile(0.5), 250, 10);
  EXPECT_NEAR(h.quantile(0.99), 495, 10);
  EXPECT_EQ(h.quantile(1.0), 500);
  h.add(5000);  // beyond the range: last bin, exact maximum
  EXPECT_EQ(h.max(), 5000);
  EXPECT_EQ(h.quantile(1.0), 5000);
}

TEST(Netem, CommandsSendUdpToANetemBandAndCutWithFullLoss) {
  const LinkConfig c = config(10.0, 2.0, 5.0);
  const auto setup = netem_setup("ns-a", "veth0", c);
  ASSERT_EQ(setup.size(), 3u);
  auto joined = [](const Argv& a) {
    std::string s;
    for (const auto& w : a) s += w + " ";
    return s;
  };
  EXPECT_EQ(joined(setup[0]).rfind("tc -n ns-a qdisc add dev veth0 root handle 1: prio", 0), 0u);
  EXPECT_NE(joined(setup[1]).find("parent 1:3 handle 30: netem limit 100000 delay 10.000ms "
                                  "2.000ms loss random 5.000%"),
            std::string::npos);
  EXPECT_NE(joined(setup[2]).find("u32 match ip protocol 17 0xff flowid 1:3"), std::string::npos);
  EXPECT_NE(joined(netem_change("ns-a", "veth0", c, true)).find("loss random 100.000%"),
            std::string::npos);
  EXPECT_EQ(joined(netem_args(config(0.0, 0.0, 0.0), false)), "netem limit 100000 delay 0.000ms ");
  const std::string tc_out =
      "qdisc netem 30: parent 1:3 limit 100000 delay 10ms  2ms loss 5%\n"
      " Sent 123456 bytes 789 pkt (dropped 41, overlimits 0 requeues 0)\n"
      " backlog 0b 0p requeues 0\n";
  const NetemStats s = parse_netem_stats(tc_out);
  EXPECT_TRUE(s.found);
  EXPECT_EQ(s.bytes, 123456u);
  EXPECT_EQ(s.packets, 789u);
  EXPECT_EQ(s.dropped, 41u);
  EXPECT_FALSE(parse_netem_stats("qdisc prio 1: root\n").found);
}
