// gustguard-linkem on the veth between two namespaces, with plain UDP datagrams (sequence numbers,
// send times on CLOCK_MONOTONIC, which both namespaces share): it delays by what it is told (no
// datagram arrives earlier than delay - jitter, order kept, every one counted), drops the
// percentage, cuts and restores (signals, control file, a timed cut), leaves the other direction
// alone when told to, removes its rules on SIGTERM and SIGINT, and refuses a namespace with real
// interfaces in it (the machine's own). How close each delay comes to the one asked for is
// printed, a benchmark figure (docs/latency.md), not asserted. Root and `ip netns` needed
// (GTEST_SKIP otherwise). RUN_SERIAL.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "netns.hpp"
#include "system_helpers.hpp"

using namespace gg_system;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kPort = 47999;  // [-] UDP port of the test's receiver (no DDS in these namespaces)

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// A UDP socket created in namespace `ns` (this thread enters it and comes back; the socket stays
// in the namespace it was made in).
int socket_in(const std::string& ns) {
  const int own = open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  const int target = open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
  int s = -1;
  if (own >= 0 && target >= 0 && setns(target, CLONE_NEWNET) == 0) {
    s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    setns(own, CLONE_NEWNET);
  }
  if (own >= 0) close(own);
  if (target >= 0) close(target);
  return s;
}

sockaddr_in address(const char* ip) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(kPort);
  inet_pton(AF_INET, ip, &a.sin_addr);
  return a;
}

// n datagrams from namespace `from` to `to_ip` (bound in namespace `to`), one every spacing_us,
// then `drain_s` to let the last ones arrive. Per datagram: send and arrival times [ns] (-1: lost)
// and the order in which they arrived.
struct Flow {
  std::vector<std::int64_t> sent, arrived;
  std::vector<int> order;
  int received() const { return static_cast<int>(order.size()); }
  std::vector<double> delays_ms() const {
    std::vector<double> v;
    for (size_t i = 0; i < sent.size(); ++i)
      if (arrived[i] >= 0) v.push_back((arrived[i] - sent[i]) * 1e-6);
    return v;
  }
  bool in_order() const { return std::is_sorted(order.begin(), order.end()); }
};

Flow send_flow(const std::string& from, const std::string& to, const char* to_ip, int n,
               int spacing_us, double drain_s = 0.5) {
  Flow f;
  f.sent.assign(n, -1);
  f.arrived.assign(n, -1);
  const int tx = socket_in(from), rx = socket_in(to);
  EXPECT_GE(tx, 0);
  EXPECT_GE(rx, 0);
  const sockaddr_in dst = address(to_ip);
  EXPECT_EQ(bind(rx, reinterpret_cast<const sockaddr*>(&dst), sizeof dst), 0) << strerror(errno);
  timeval tv{0, 20'000};
  setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    std::int32_t seq = 0;
    while (!done) {
      if (recv(rx, &seq, sizeof seq, 0) == static_cast<ssize_t>(sizeof seq) && seq >= 0 &&
          seq < n && f.arrived[seq] < 0) {
        f.arrived[seq] = now_ns();
        f.order.push_back(seq);
      }
    }
  });
  auto next = Clock::now();
  for (std::int32_t i = 0; i < n; ++i) {
    std::this_thread::sleep_until(next);
    next += std::chrono::microseconds(spacing_us);
    f.sent[i] = now_ns();
    sendto(tx, &i, sizeof i, 0, reinterpret_cast<const sockaddr*>(&dst), sizeof dst);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(drain_s));
  done = true;
  receiver.join();
  close(tx);
  close(rx);
  return f;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

std::string prerequisites() {
  if (!have("gustguard-linkem")) return "gustguard-linkem is not built";
  return netns_unavailable();
}

// Polls the emulator's stats file until pred holds (its state changes are written at once).
bool wait_stats(const LinkEmulator& em, const std::function<bool(const nlohmann::json&)>& pred) {
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < end) {
    const auto s = em.stats();
    if (!s.is_null() && pred(s)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

std::uint64_t count(const nlohmann::json& s, const char* dir, const char* what) {
  return s[dir][what].get<std::uint64_t>();
}

}  // namespace

TEST(LinkEm, DelaysEachDatagramAtLeastByItsDelayAndKeepsTheirOrder) {
  TempDir tmp("linkem-delay");
  std::string names;
  {
    GG_NETNS_PAIR_OR_SKIP(net, "d", prerequisites());
    names = net.a() + " " + net.b();
    const Flow before = send_flow(net.a(), net.b(), kAddrB, 200, 1000, 0.2);
    ASSERT_EQ(before.received(), 200);
    LinkEmulator em(net,
                    {"--delay-ms", "10", "--jitter-ms", "2", "--seed", "3", "--rt-priority", "90"},
                    tmp.path());
    ASSERT_TRUE(em.error().empty()) << em.error();
    const Flow ab = send_flow(net.a(), net.b(), kAddrB, 500, 1000);
    const Flow ba = send_flow(net.b(), net.a(), kAddrA, 300, 1000);
    ASSERT_EQ(em.stop(), 0) << em.log();
    for (const auto* f : {&ab, &ba}) {
      EXPECT_EQ(f->received(), static_cast<int>(f->sent.size()));
      EXPECT_TRUE(f->in_order());
      const auto d = f->delays_ms();
      // Jitter is +-2 ms around 10, and a datagram never overtakes the one before: none may come
      // in under 8 ms, whatever the machine's load.
      EXPECT_GE(*std::min_element(d.begin(), d.end()), 8.0);
    }
    const auto s = em.stats();
    EXPECT_EQ(count(s, "a_to_b", "delayed"), 500u) << s.dump(2);
    EXPECT_EQ(count(s, "b_to_a", "delayed"), 300u) << s.dump(2);
    EXPECT_EQ(count(s, "a_to_b", "dropped") + count(s, "a_to_b", "cut"), 0u);
    EXPECT_FALSE(s["running"].get<bool>());
    const auto bd = before.delays_ms(), d = ab.delays_ms();
    std::printf(
        "[ linkem 10 +- 2 ms ] a_to_b one-way ms: median %.3f, p99 %.3f, max %.3f (without the "
        "emulator: median %.3f, p99 %.3f); emulator hold median %.3f p99 %.3f, late p99 %.3f\n",
        quantile(d, 0.5), quantile(d, 0.99), quantile(d, 1.0), quantile(bd, 0.5),
        quantile(bd, 0.99), s["a_to_b"]["hold_ms"]["median"].get<double>(),
        s["a_to_b"]["hold_ms"]["p99"].get<double>(), s["a_to_b"]["late_ms"]["p99"].get<double>());
  }
  const auto left = netns_list();
  for (const auto& ns : left) EXPECT_EQ(names.find(ns), std::string::npos) << ns << " left";
}

TEST(LinkEm, OneDirectionLeavesTheOtherAlone) {
  TempDir tmp("linkem-onedir");
  GG_NETNS_PAIR_OR_SKIP(net, "o", prerequisites());
  LinkEmulator em(net, {"--delay-ms", "30", "--direction", "a_to_b"}, tmp.path());
  ASSERT_TRUE(em.error().empty()) << em.error();
  const std::string rules = iptables_rules(net.a());
  EXPECT_NE(rules.find("-A OUTPUT -o " + net.dev_a() + " -p udp -j GG-LINKEM"), std::string::npos)
      << rules;
  EXPECT_EQ(rules.find("-A INPUT"), std::string::npos) << rules;
  const Flow ab = send_flow(net.a(), net.b(), kAddrB, 100, 1000);
  const Flow ba = send_flow(net.b(), net.a(), kAddrA, 100, 1000);
  ASSERT_EQ(em.stop(), 0) << em.log();
  EXPECT_EQ(ab.received(), 100);
  EXPECT_EQ(ba.received(), 100);
  const auto d = ab.delays_ms();
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 30.0);
  const auto s = em.stats();
  EXPECT_EQ(count(s, "a_to_b", "delayed"), 100u);
  EXPECT_EQ(count(s, "b_to_a", "packets"), 0u) << "b_to_a reached the emulator";
  const auto bd = ba.delays_ms();
  std::printf("[ linkem a_to_b 30 ms ] a_to_b median %.3f ms; b_to_a (untouched) median %.3f ms\n",
              quantile(d, 0.5), quantile(bd, 0.5));
}

TEST(LinkEm, DropsThePercentageOverManyDatagrams) {
  TempDir tmp("linkem-loss");
  GG_NETNS_PAIR_OR_SKIP(net, "l", prerequisites());
  LinkEmulator em(net, {"--loss-pct", "20", "--seed", "11"}, tmp.path());
  ASSERT_TRUE(em.error().empty()) << em.error();
  const int n = 4000;
  const Flow f = send_flow(net.a(), net.b(), kAddrB, n, 250);
  ASSERT_EQ(em.stop(), 0) << em.log();
  const auto s = em.stats();
  const auto dropped = count(s, "a_to_b", "dropped"), delayed = count(s, "a_to_b", "delayed");
  EXPECT_EQ(dropped + delayed, static_cast<std::uint64_t>(n)) << s.dump(2);
  // Every datagram it let through arrived, and only those.
  EXPECT_EQ(static_cast<std::uint64_t>(f.received()), delayed);
  const double sigma = std::sqrt(n * 0.2 * 0.8);  // binomial
  EXPECT_NEAR(static_cast<double>(dropped), n * 0.2, 5 * sigma);
  std::printf("[ linkem loss 20 %% ] %llu of %d dropped (%.2f %%)\n",
              static_cast<unsigned long long>(dropped), n, 100.0 * dropped / n);
}

TEST(LinkEm, CutsAndRestoresBySignalAndByControlFile) {
  TempDir tmp("linkem-cut");
  GG_NETNS_PAIR_OR_SKIP(net, "c", prerequisites());
  const fs::path control = tmp.path() / "cut";
  LinkEmulator em(net, {"--cut-file", control.string()}, tmp.path());
  ASSERT_TRUE(em.error().empty()) << em.error();
  auto cut_is = [&](bool v) {
    return wait_stats(em, [v](const nlohmann::json& s) { return s["cut_active"] == v; });
  };
  // Until SIGUSR2.
  em.signal(SIGUSR1);
  ASSERT_TRUE(cut_is(true));
  EXPECT_EQ(send_flow(net.a(), net.b(), kAddrB, 100, 500, 0.2).received(), 0);
  EXPECT_EQ(send_flow(net.b(), net.a(), kAddrA, 50, 500, 0.2).received(), 0);
  em.signal(SIGUSR2);
  ASSERT_TRUE(cut_is(false));
  EXPECT_EQ(send_flow(net.a(), net.b(), kAddrB, 100, 500, 0.2).received(), 100);
  // While the control file exists.
  std::ofstream(control).put('\n');
  ASSERT_TRUE(cut_is(true));
  EXPECT_EQ(send_flow(net.a(), net.b(), kAddrB, 100, 500, 0.2).received(), 0);
  fs::remove(control);
  ASSERT_TRUE(cut_is(false));
  EXPECT_EQ(send_flow(net.a(), net.b(), kAddrB, 100, 500, 0.2).received(), 100);
  ASSERT_EQ(em.stop(), 0) << em.log();
  const auto s = em.stats();
  EXPECT_EQ(count(s, "a_to_b", "cut"), 200u) << s.dump(2);
  EXPECT_EQ(count(s, "b_to_a", "cut"), 50u) << s.dump(2);
  EXPECT_EQ(count(s, "a_to_b", "delayed"), 200u);
  EXPECT_EQ(s["cuts"].get<int>(), 2);
}

// A scheduled window (--cut 0.5:0.2, from the emulator's start) and a SIGUSR1 cut that ends by
// itself (--cut-for-s 0.2), 1 datagram per ms: two contiguous stretches lost, each counted.
TEST(LinkEm, TimedCutsLoseOneContiguousStretchEach) {
  TempDir tmp("linkem-timedcut");
  GG_NETNS_PAIR_OR_SKIP(net, "t", prerequisites());
  LinkEmulator em(net, {"--cut", "0.5:0.2", "--cut-for-s", "0.2"}, tmp.path());
  ASSERT_TRUE(em.error().empty()) << em.error();
  std::thread cutter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    em.signal(SIGUSR1);
  });
  const int n = 1500;
  const Flow f = send_flow(net.a(), net.b(), kAddrB, n, 1000);
  cutter.join();
  ASSERT_EQ(em.stop(), 0) << em.log();
  std::vector<std::pair<int, int>> stretches;  // [first, last] seq of each run of losses
  for (int i = 0; i < n; ++i) {
    if (f.arrived[i] >= 0) continue;
    if (!stretches.empty() && stretches.back().second == i - 1) {
      stretches.back().second = i;
    } else {
      stretches.push_back({i, i});
    }
  }
  ASSERT_EQ(stretches.size(), 2u) << "the datagrams lost are not two stretches";
  const int lost = (stretches[0].second - stretches[0].first + 1) +
                   (stretches[1].second - stretches[1].first + 1);
  const auto s = em.stats();
  EXPECT_EQ(count(s, "a_to_b", "cut"), static_cast<std::uint64_t>(lost));
  EXPECT_EQ(s["cuts"].get<int>(), 2);
  // The two cuts of 0.2 s by the emulator's own stamps: it stamps a cut's start and end when its
  // loop wakes, each late by that wake-up, so the sum may fall a few milliseconds short (0.39985 s
  // alone, 0.3985 s beside the suite); the datagrams lost above are the exact measure.
  EXPECT_GE(s["cut_s"].get<double>(), 0.4 - 5e-3);
  std::printf(
      "[ linkem cuts 2 x 0.2 s ] datagrams (1 per ms) lost: seq %d..%d and %d..%d; cut for %.4f s "
      "in all\n",
      stretches[0].first, stretches[0].second, stretches[1].first, stretches[1].second,
      s["cut_s"].get<double>());
}

TEST(LinkEm, RemovesItsRulesOnSigtermAndSigintAndClearsAKilledOnesRules) {
  TempDir tmp("linkem-rules");
  const std::string own_before = prerequisites().empty() ? iptables_rules("") : "";
  std::string names;
  {
    GG_NETNS_PAIR_OR_SKIP(net, "r", prerequisites());
    names = net.a() + " " + net.b();
    const std::string clean = iptables_rules(net.a());
    for (int sig : {SIGTERM, SIGINT}) {
      LinkEmulator em(net, {"--delay-ms", "50"}, tmp.path());
      ASSERT_TRUE(em.error().empty()) << em.error();
      EXPECT_NE(iptables_rules(net.a()).find("GG-LINKEM"), std::string::npos);
      em.signal(sig);
      EXPECT_EQ(em.stop(), 0) << em.log();
      EXPECT_EQ(iptables_rules(net.a()), clean) << "signal " << sig;
    }
    {
      // SIGKILL leaves its rules; --queue-bypass lets the packets through meanwhile, and the
      // next emulator in the namespace removes them first.
      LinkEmulator em(net, {"--delay-ms", "50"}, tmp.path());
      ASSERT_TRUE(em.error().empty()) << em.error();
      em.signal(SIGKILL);
      em.stop();
    }
    EXPECT_NE(iptables_rules(net.a()).find("GG-LINKEM"), std::string::npos);
    EXPECT_EQ(send_flow(net.a(), net.b(), kAddrB, 50, 1000, 0.2).received(), 50);
    LinkEmulator next(net, {}, tmp.path());
    ASSERT_TRUE(next.error().empty()) << next.error();
    EXPECT_EQ(next.stop(), 0);
    EXPECT_NE(next.log().find("removed a previous emulator's chain"), std::string::npos)
        << next.log();
    EXPECT_EQ(iptables_rules(net.a()), clean);
  }
  for (const auto& ns : netns_list()) EXPECT_EQ(names.find(ns), std::string::npos) << ns;
  EXPECT_EQ(iptables_rules(""), own_before) << "the machine's own rules changed";
}

// A name for this process's own network namespace (the machine's): the emulator must refuse it,
// since it holds real interfaces, and change nothing. The name is not one a reaper of test
// namespaces matches, and is removed (the name only) at the end.
TEST(LinkEm, RefusesTheMachinesOwnNamespaceAndBadDevices) {
  const std::string skip = prerequisites();
  if (!skip.empty()) GTEST_SKIP() << skip;
  TempDir tmp("linkem-refuse");
  const std::string own_rules = iptables_rules("");
  const std::string alias = "ggownns" + std::to_string(getpid());
  std::string out;
  ASSERT_EQ(run("ip netns attach " + alias + " " + std::to_string(getpid()), &out), 0) << out;
  struct Unname {
    std::string n;
    ~Unname() { run("ip netns del " + n); }
  } unname{alias};
  std::string devs;
  run("ls /sys/class/net", &devs);
  std::string first_dev;
  for (std::istringstream in(devs); in >> first_dev && first_dev == "lo";) {
  }
  const std::string linkem = bin("gustguard-linkem");
  EXPECT_EQ(run(linkem + " --netns " + alias + " --dev " + first_dev, &out), 2) << out;
  EXPECT_NE(out.find("refusing to touch it"), std::string::npos) << out;
  EXPECT_EQ(iptables_rules(""), own_rules);
  EXPECT_EQ(run(linkem + " --netns gg-no-such-namespace --dev x", &out), 2) << out;
  EXPECT_NE(out.find("no network namespace"), std::string::npos) << out;
  EXPECT_EQ(run(linkem + " --dev x", &out), 2) << out;
  NetnsPair net("f", "gg-lk-");
  ASSERT_TRUE(net.error().empty()) << net.error();
  EXPECT_EQ(run(linkem + " --netns " + net.a() + " --dev lo", &out), 2) << out;
  EXPECT_NE(out.find("not a veth"), std::string::npos) << out;
  EXPECT_EQ(run(linkem + " --netns " + net.a() + " --dev nothere0", &out), 2) << out;
  EXPECT_EQ(run(linkem + " --netns " + net.a() + " --dev " + net.dev_a() + " --loss-pct 120", &out),
            2)
      << out;
  EXPECT_NE(out.find("loss_pct"), std::string::npos) << out;
  EXPECT_EQ(iptables_rules(net.a()).find("GG-LINKEM"), std::string::npos);
}
