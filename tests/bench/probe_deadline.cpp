// gustguard-probe-deadline: how Fast DDS counts a requested deadline, against DeadlineMonitor
// (services/common/include/gustguard/dds/deadline.hpp), on this machine.
//
//   gustguard-probe-deadline [--deadline-ms D] [--periods-ms P,P,...] [--seconds S] [--domain N]
//
// Two participants in this process, over the project's loopback profile: a writer sends every P
// ms for S seconds, a reader requests the deadline D (declared as DDS QoS) and takes every
// sample. Prints one line per period: samples, the misses Fast DDS reported, and the misses of
// the gaps between the samples' reception times (what the services count). With every P < D
// there is no miss to count; a count above that of the gaps is the timer's, not the flow's.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "gustguard/dds/run/node.hpp"

namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;
namespace fdds = eprosima::fastdds::dds;

int main(int argc, char** argv) {
  double deadline_ms = 15.0, seconds = 2.0;
  std::vector<double> periods_ms = {10.0, 13.0, 14.2, 14.6, 14.9};
  int domain = 230;
  CLI::App app("Fast DDS requested-deadline counting against the services' own count");
  app.add_option("--deadline-ms", deadline_ms, "requested deadline [ms]")
      ->check(CLI::PositiveNumber);
  app.add_option("--periods-ms", periods_ms, "writer periods [ms]")->delimiter(',');
  app.add_option("--seconds", seconds, "seconds per period")->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  // The project's profile keeps every participant on loopback.
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", GUSTGUARD_SOURCE_DIR "/deploy/qos/loopback.xml", 0);

  const double d = deadline_ms * 1e-3;
  ggdds::Participant pw(domain, "probe-deadline-writer");
  ggdds::Participant pr(domain, "probe-deadline-reader");
  ggdds::StateWriter w(pw, ggdds::topic::kState, ggdds::data_profile(ggdds::Clock::kRealtime),
                       ggdds::Deadline{d, true});
  ggdds::StateReader r(pr, ggdds::topic::kState, ggdds::control_profile(ggdds::Clock::kRealtime),
                       ggdds::Deadline{d, true});
  for (int i = 0; i < 500 && (w.matched() < 1 || r.matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (w.matched() < 1) {
    std::fprintf(stderr, "gustguard-probe-deadline: writer and reader did not match\n");
    return 1;
  }
  std::printf("deadline %.3f ms\n%10s %8s %14s %14s\n", deadline_ms, "period_ms", "samples",
              "fastdds_misses", "gap_misses");
  long seq = 0;
  for (double p_ms : periods_ms) {
    ggdds::DeadlineMonitor gaps(d);
    fdds::RequestedDeadlineMissedStatus st;
    r.get()->get_requested_deadline_missed_status(st);
    const long dds0 = st.total_count;
    const int n = static_cast<int>(seconds * 1e3 / p_ms);
    auto next = std::chrono::steady_clock::now();
    msg::State s, t;
    fdds::SampleInfo info;
    for (int i = 0; i < n; ++i) {
      next += std::chrono::nanoseconds(static_cast<long>(p_ms * 1e6));
      std::this_thread::sleep_until(next);
      ggdds::stamp(s.hdr(), seq, seq, 0.0, 0);
      ++seq;
      w.write(s);
      for (int k = 0; k < 100; ++k) {
        if (r.get()->take_next_sample(&t, &info) ==
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          gaps.sample(static_cast<std::uint64_t>(info.reception_timestamp.to_ns()));
          break;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(20));
      }
    }
    gaps.end(ggdds::wall_ns());
    r.get()->get_requested_deadline_missed_status(st);
    // The last sample's own deadline expires during the pause below the next period starts
    // with; Fast DDS's count is read before it.
    std::printf("%10.2f %8d %14ld %14llu\n", p_ms, n, st.total_count - dds0,
                static_cast<unsigned long long>(gaps.misses(ggdds::wall_ns())));
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(3 * deadline_ms)));
  }
  return 0;
}
