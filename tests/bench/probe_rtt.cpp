// gustguard-probe-rtt: DDS round trips between two processes (normally in two network
// namespaces, with gustguard-linkem on the veth between them), the way the NMPC worker's hop
// goes: a State out, a Plan back, on the project's realtime profiles (reliable writers,
// best-effort control readers) from FASTRTPS_DEFAULT_PROFILES_FILE (deploy/qos/make-multihost.sh).
//
//   gustguard-probe-rtt --role pong --domain N [--idle-exit-s S]
//   gustguard-probe-rtt --role ping --domain N [--count C] [--warmup W] [--period-ms P]
//                       [--match-timeout-s T] [--json FILE] [--label TEXT]
//
// pong answers each ping (topic gustguard/probe/ping, a State) with a Plan carrying the ping's
// seq (gustguard/probe/pong), inline on the receive thread, until SIGTERM/SIGINT or S seconds
// without a ping. ping sends W + C pings every P ms and times each answer on its own steady
// clock, so no clock needs synchronising; the first W are not counted (discovery, first
// allocations). It prints and writes (--json) sent, received, lost, min/median/p99/max [ms].
// Exit codes: 0, 1 (no match or no answer at all), 2 (bad options).
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/scheme/run_summary.hpp"

namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;
using Clock = std::chrono::steady_clock;

namespace {
constexpr const char* kPingTopic = "gustguard/probe/ping";
constexpr const char* kPongTopic = "gustguard/probe/pong";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

bool wait_matched(const std::function<bool()>& ok, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ok() && Clock::now() < end && !g_stop)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return ok();
}

int pong(int domain, double idle_exit_s) {
  ggdds::Participant p(domain, "probe-rtt-pong");
  ggdds::StateReader in(p, kPingTopic, ggdds::control_profile(ggdds::Clock::kRealtime));
  ggdds::PlanWriter out(p, kPongTopic, ggdds::data_profile(ggdds::Clock::kRealtime));
  std::mutex m;
  std::atomic<long> answered{0};
  std::atomic<std::int64_t> last_ping_ns{Clock::now().time_since_epoch().count()};
  msg::Plan plan;
  in.on_data([&] {
    std::lock_guard<std::mutex> l(m);
    msg::State s;
    while (in.take(s)) {
      plan.hdr() = s.hdr();  // seq and the ping's stamp go back as they came
      out.write(plan);
      ++answered;
      last_ping_ns = Clock::now().time_since_epoch().count();
    }
  });
  std::printf("pong: domain %d, answering\n", domain);
  std::fflush(stdout);
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const double idle = (Clock::now().time_since_epoch().count() - last_ping_ns) * 1e-9;
    if (idle_exit_s > 0.0 && idle > idle_exit_s) break;
  }
  in.stop_handler();
  std::printf("pong: answered %ld pings\n", answered.load());
  return 0;
}

int ping(int domain, int count, int warmup, double period_ms, double match_timeout_s,
         const std::string& json_file, const std::string& label) {
  ggdds::Participant p(domain, "probe-rtt-ping");
  ggdds::StateWriter out(p, kPingTopic, ggdds::data_profile(ggdds::Clock::kRealtime));
  ggdds::PlanReader in(p, kPongTopic, ggdds::control_profile(ggdds::Clock::kRealtime));
  if (!wait_matched([&] { return out.matched() > 0 && in.matched() > 0; }, match_timeout_s)) {
    std::fprintf(stderr, "gustguard-probe-rtt: no pong matched within %.1f s\n", match_timeout_s);
    return 1;
  }
  const int total = warmup + count;
  std::vector<Clock::time_point> sent(total);
  std::vector<double> rtt_ms(total, -1.0);
  std::mutex m;
  in.on_data([&] {
    msg::Plan plan;
    while (in.take(plan)) {
      const auto now = Clock::now();
      const long long seq = plan.hdr().seq();
      std::lock_guard<std::mutex> l(m);
      if (seq >= 0 && seq < total && rtt_ms[seq] < 0.0)
        rtt_ms[seq] = std::chrono::duration<double, std::milli>(now - sent[seq]).count();
    }
  });
  msg::State s;
  auto next = Clock::now();
  for (int i = 0; i < total && !g_stop; ++i) {
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double, std::milli>(period_ms));
    ggdds::stamp(s.hdr(), i, i, 0.0);
    {
      std::lock_guard<std::mutex> l(m);
      sent[i] = Clock::now();
    }
    out.write(s);
  }
  // The answers still on their way (a round trip over the slowest emulated link is 0.1 s).
  std::this_thread::sleep_for(std::chrono::seconds(1));
  in.stop_handler();
  std::vector<double> v;
  for (int i = warmup; i < total; ++i)
    if (rtt_ms[i] >= 0.0) v.push_back(rtt_ms[i]);
  namespace gs = gustguard::scheme;
  const double med = gs::percentile(v, 0.5), p99 = gs::percentile(v, 0.99);
  const double mn = v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
  const double mx = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  std::printf(
      "%s%sping: sent %d, answered %zu, lost %zu; rtt ms min %.3f median %.3f p99 %.3f "
      "max %.3f\n",
      label.c_str(), label.empty() ? "" : ": ", count, v.size(),
      static_cast<std::size_t>(count) - v.size(), mn, med, p99, mx);
  if (!json_file.empty()) {
    nlohmann::json j = {{"label", label},
                        {"count", count},
                        {"answered", v.size()},
                        {"lost", static_cast<std::size_t>(count) - v.size()},
                        {"period_ms", period_ms},
                        {"rtt_ms", {{"min", mn}, {"median", med}, {"p99", p99}, {"max", mx}}}};
    std::ofstream(json_file) << j.dump(2) << "\n";
  }
  return v.empty() ? 1 : 0;
}
}  // namespace

int main(int argc, char** argv) {
  std::string role, json_file, label;
  int domain = 0, count = 1000, warmup = 50;
  double period_ms = 10.0, match_timeout_s = 20.0, idle_exit_s = 0.0;
  CLI::App app("DDS round trips (State out, Plan back) between two processes");
  app.add_option("--role", role, "ping | pong")->required()->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("--domain", domain, "DDS domain id")->required()->check(CLI::Range(0, 232));
  app.add_option("--count", count, "pings counted")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "pings sent first and not counted")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--period-ms", period_ms, "between pings [ms]")->check(CLI::PositiveNumber);
  app.add_option("--match-timeout-s", match_timeout_s, "wait this long for the other side [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--idle-exit-s", idle_exit_s, "pong: exit after this long without a ping [s]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--json", json_file, "ping: write the figures here");
  app.add_option("--label", label, "ping: a label for the figures");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    std::fprintf(stderr,
                 "gustguard-probe-rtt: set FASTRTPS_DEFAULT_PROFILES_FILE (a profile of "
                 "deploy/qos/, e.g. written by make-multihost.sh)\n");
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  return role == "pong" ? pong(domain, idle_exit_s)
                        : ping(domain, count, warmup, period_ms, match_timeout_s, json_file, label);
}
