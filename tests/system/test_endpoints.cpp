// The services' DDS endpoints against a real participant: the state filter of the worker's
// reader, inline handlers and their stop, the teardown watchdog, the deadline monitor.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/dds/testing/raw_writer.hpp"
#include "system_helpers.hpp"

using namespace gg_system;
namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;

// A reader through the every-n-th filter (the NMPC worker's state reader) gets seq % n == 0 and
// the end-of-run marker, nothing else, in order; an unfiltered reader of the same writer gets all.
TEST(Samples, FilteredStateReaderGetsEveryNthAndTheEndOfRun) {
  EXPECT_TRUE(ggdds::every_nth_passes(20, 0, 10));
  EXPECT_FALSE(ggdds::every_nth_passes(21, 0, 10));
  EXPECT_TRUE(ggdds::every_nth_passes(23, msg::kFlagEndOfRun, 10));
  const int domain = test_domain(9);
  std::vector<long long> filtered, all;
  {
    ggdds::Participant pw(domain, "system-test-filter-writer");
    ggdds::Participant pr(domain, "system-test-filter-reader");
    const std::string prof = ggdds::data_profile(ggdds::Clock::kLockstep);
    ggdds::StateWriter w(pw, ggdds::topic::kState, prof);
    ggdds::StateReader every10(pr, ggdds::topic::kState, prof, {}, 10);
    ggdds::StateReader every1(pr, ggdds::topic::kState, prof);
    for (int i = 0; i < 500 && (w.matched() < 2 || every10.matched() < 1 || every1.matched() < 1);
         ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_EQ(w.matched(), 2);
    for (long seq = 0; seq <= 23; ++seq) {
      msg::State m;
      ggdds::stamp(m.hdr(), seq, seq / 10, seq * 0.001, seq == 23 ? msg::kFlagEndOfRun : 0);
      ASSERT_TRUE(w.write(m));
    }
    ASSERT_TRUE(w.wait_acked(std::chrono::milliseconds(3000)));
    msg::State m;
    ggdds::WriterId from{};
    for (int i = 0; i < 100 && all.size() < 24; ++i) {
      while (every10.take(m)) filtered.push_back(m.hdr().seq());
      while (every1.take(m, nullptr, &from)) all.push_back(m.hdr().seq());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    while (every10.take(m)) filtered.push_back(m.hdr().seq());
    // The readers know the writer they matched, as the samples name it.
    ASSERT_EQ(every1.matched_writers().size(), 1u);
    EXPECT_EQ(every1.matched_writers()[0], from);
    EXPECT_EQ(every10.matched_writers(), every1.matched_writers());
    EXPECT_EQ(every1.writers_lost(), 0u);
    // A second writer's participant comes and goes (a process that ends): matched, then counted
    // as lost.
    {
      ggdds::Participant p2(domain, "system-test-filter-writer-2");
      ggdds::StateWriter w2(p2, ggdds::topic::kState, prof);
      for (int i = 0; i < 500 && every1.matched_writers().size() < 2; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      EXPECT_EQ(every1.matched_writers().size(), 2u);
    }
    for (int i = 0; i < 500 && every1.writers_lost() < 1; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_EQ(every1.writers_lost(), 1u);
    ASSERT_EQ(every1.matched_writers().size(), 1u);
    EXPECT_EQ(every1.matched_writers()[0], from);
  }
  EXPECT_EQ(filtered, (std::vector<long long>{0, 10, 20, 23}));
  EXPECT_EQ(all.size(), 24u);
  remove_orphan_port_files(domain);
}

// Reader::on_data: the handler runs on Fast DDS's thread for every sample, under the caller's
// mutex when served inline; stop_handler() waits for a handler that is running and none runs
// after it, though samples keep arriving.
TEST(Samples, InlineHandlerRunsOnDataAndNeverAfterStop) {
  const int domain = test_domain(16);
  {
    ggdds::Participant pw(domain, "system-test-inline-writer");
    ggdds::Node node("indi", domain, ggdds::Clock::kLockstep);
    const std::string prof = ggdds::data_profile(ggdds::Clock::kLockstep);
    ggdds::StateWriter w(pw, ggdds::topic::kState, prof);
    ggdds::StateReader r(node.participant(), ggdds::topic::kState, prof);
    std::mutex m;
    std::vector<long long> seen;  // guarded by m
    std::atomic<bool> in_handler{false}, slow{false};
    std::atomic<int> after_stop{0};
    std::atomic<bool> stopped{false};
    ggdds::serve(node, r, true, m, [&] {
      in_handler = true;
      msg::State s;
      while (r.take(s)) seen.push_back(s.hdr().seq());
      if (stopped) ++after_stop;
      if (slow) std::this_thread::sleep_for(std::chrono::milliseconds(300));
      in_handler = false;
    });
    for (int i = 0; i < 500 && (w.matched() < 1 || r.matched() < 1); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_EQ(w.matched(), 1);
    auto write = [&](long seq) {
      msg::State s;
      ggdds::stamp(s.hdr(), seq, seq / 10, seq * 0.001);
      ASSERT_TRUE(w.write(s));
    };
    for (long seq = 0; seq < 50; ++seq) write(seq);
    ASSERT_TRUE(w.wait_acked(std::chrono::milliseconds(3000)));
    for (int i = 0; i < 200; ++i) {
      {
        std::lock_guard<std::mutex> l(m);
        if (seen.size() >= 50) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    {
      std::lock_guard<std::mutex> l(m);
      ASSERT_EQ(seen.size(), 50u);
      for (long seq = 0; seq < 50; ++seq) EXPECT_EQ(seen[seq], seq);
    }
    // A handler that is still running when the stop comes: stop_handler() waits for it.
    // Written from a thread of its own: both participants are in this process, and Fast DDS's
    // intra-process delivery runs the handler on the writing thread.
    slow = true;
    std::thread writer([&] { write(50); });
    for (int i = 0; i < 2000 && !in_handler; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const bool was_running = in_handler.load();
    const auto t0 = std::chrono::steady_clock::now();
    r.stop_handler();
    const auto waited = std::chrono::steady_clock::now() - t0;
    const bool still_running = in_handler.load();
    writer.join();
    ASSERT_TRUE(was_running);
    EXPECT_FALSE(still_running) << "stop_handler() returned while the handler ran";
    EXPECT_GE(waited, std::chrono::milliseconds(100));
    stopped = true;
    for (long seq = 51; seq < 60; ++seq) write(seq);
    ASSERT_TRUE(w.wait_acked(std::chrono::milliseconds(3000)));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(after_stop.load(), 0);
    std::lock_guard<std::mutex> l(m);
    EXPECT_EQ(seen.size(), 51u);
  }
  remove_orphan_port_files(domain);
}

// The teardown watchdog: a process whose DDS teardown hangs after teardown_begins(rc) exits with
// rc after kTeardownLimit (here a child that would otherwise sleep for 20 s and exit 0).
TEST(Services, TeardownWatchdogEndsAHungTeardown) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ggdds::teardown_begins(7);
    std::this_thread::sleep_for(std::chrono::seconds(20));
    _exit(0);
  }
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 150 && done == 0; ++i) {
    done = waitpid(child, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (done == 0) {
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
    FAIL() << "the child was still running after 15 s";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

// DeadlineMonitor: one miss per whole period without a sample, the silence since the last sample
// counted until the run ends (and kept), none before the first sample; a clock step back starts
// over.
TEST(Samples, DeadlineMonitorCountsEveryPeriodWithoutASample) {
  const std::uint64_t ms = 1000000;
  ggdds::DeadlineMonitor off;
  EXPECT_FALSE(off.enabled());
  off.sample(1 * ms);
  EXPECT_EQ(off.misses(100 * ms), 0u);

  ggdds::DeadlineMonitor m(0.015);  // 15 ms
  ASSERT_TRUE(m.enabled());
  EXPECT_EQ(m.misses(1000 * ms), 0u) << "no sample yet";
  m.sample(1000 * ms);
  m.sample(1010 * ms);
  m.sample(1024900000);  // 14.9 ms: in time
  EXPECT_EQ(m.misses(1030 * ms), 0u);
  m.sample(1040 * ms);  // 15.1 ms: one
  EXPECT_EQ(m.misses(1040 * ms), 1u);
  m.sample(1077 * ms);  // 37 ms: two (at 15 and 30 ms)
  EXPECT_EQ(m.misses(1077 * ms), 3u);
  EXPECT_EQ(m.misses(1091 * ms), 3u) << "14 ms since the last sample";
  EXPECT_EQ(m.misses(1123 * ms), 6u)
      << "46 ms since the last sample: a stopped flow goes on missing";
  m.sample(1050 * ms);  // a clock step back: the flow starts again from here
  EXPECT_EQ(m.misses(1060 * ms), 3u);
  m.sample(1061 * ms);
  m.end(1070 * ms);
  EXPECT_EQ(m.misses(5000 * ms), 3u) << "the silence after the end is not a miss";
  m.sample(6000 * ms);
  EXPECT_EQ(m.misses(6000 * ms), 3u) << "nothing counts after the end";
  m.end(7000 * ms);
  EXPECT_EQ(m.misses(7000 * ms), 3u) << "ended once";

  // A flow that stopped during the run (a worker killed) stays missed when the run ends.
  ggdds::DeadlineMonitor lost(0.015);
  lost.sample(1000 * ms);
  EXPECT_EQ(lost.misses(1046 * ms), 3u);
  lost.end(1046 * ms);
  EXPECT_EQ(lost.misses(9000 * ms), 3u);
}
