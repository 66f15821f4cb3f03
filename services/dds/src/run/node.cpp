#include "gustguard/dds/run/node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gustguard/dds/io/fields.hpp"
#include "gustguard/dds/participant/threads.hpp"

namespace gustguard::dds {

Clock parse_clock(const std::string& s) {
  if (s == "lockstep") return Clock::kLockstep;
  if (s == "realtime") return Clock::kRealtime;
  throw std::invalid_argument("--clock must be lockstep or realtime, not '" + s + "'");
}
const char* to_string(Clock c) { return c == Clock::kLockstep ? "lockstep" : "realtime"; }

const char* to_string(ServiceState s) {
  switch (s) {
    case ServiceState::kStarting:
      return "starting";
    case ServiceState::kReady:
      return "ready";
    case ServiceState::kRunning:
      return "running";
    case ServiceState::kFinished:
      return "finished";
    case ServiceState::kFailed:
      return "failed";
  }
  return "?";
}

std::string status_topic(const std::string& service) { return "gustguard/status/" + service; }

namespace {
// GUSTGUARD_CLOCK_OFFSET_MS: this process's clock that many ms ahead of the machine's, so that
// one machine can test two hosts whose clocks differ (deploy/experiments/two-hosts.sh
// --clock-offset-ms; docs/architecture.md, "Several hosts").
std::int64_t injected_offset_ns() {
  const char* v = std::getenv("GUSTGUARD_CLOCK_OFFSET_MS");
  if (v == nullptr || *v == '\0') return 0;
  char* end = nullptr;
  const double ms = std::strtod(v, &end);
  if (end == v || *end != '\0' || !std::isfinite(ms) || std::fabs(ms) > 1e6) {
    std::fprintf(stderr, "GUSTGUARD_CLOCK_OFFSET_MS: expected milliseconds, not '%s'\n", v);
    std::exit(2);
  }
  return std::llround(ms * 1e6);
}
}  // namespace

std::uint64_t wall_ns() {
  static const std::int64_t offset = injected_offset_ns();
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull +
         static_cast<std::uint64_t>(ts.tv_nsec) + static_cast<std::uint64_t>(offset);
}

void stamp(msg::Header& h, long long seq, long long tick, double sim_time_s, std::uint32_t flags) {
  h.version(msg::kIdlVersion);
  h.seq(seq);
  h.tick(tick);
  h.sim_time_s(sim_time_s);
  h.flags(flags);
  h.publish_ns(wall_ns());
}

Node::Node(const std::string& service, int domain, Clock clock)
    : service_(service),
      clock_(clock),
      participant_(std::make_unique<Participant>(domain, "gustguard-" + service, service)),
      start_(std::chrono::steady_clock::now()),
      last_status_(start_) {
  waitset_.attach_condition(stop_guard_);
}

Node::~Node() {
  // The waitset holds raw pointers to reader conditions: let it go before the participant.
  waitset_.detach_condition(stop_guard_);
}

void Node::attach(fdds::Condition& c) { waitset_.attach_condition(c); }

void Node::request_stop() {
  stop_.store(true);
  stop_guard_.set_trigger_value(true);
}

bool Node::wait(std::chrono::nanoseconds max) {
  if (stop_.load()) return false;
  const auto now = std::chrono::steady_clock::now();
  const auto status_due = last_status_ + std::chrono::seconds(1);
  auto timeout = std::min<std::chrono::nanoseconds>(max, status_due - now);
  if (timeout.count() < 0) timeout = std::chrono::nanoseconds(0);
  fdds::ConditionSeq active;
  waitset_.wait(active, Duration(static_cast<int32_t>(timeout.count() / 1000000000),
                                 static_cast<uint32_t>(timeout.count() % 1000000000)));
  if (std::chrono::steady_clock::now() >= status_due) publish_status();
  return !stop_.load();
}

void Node::publish_status() {
  last_status_ = std::chrono::steady_clock::now();
  if (publish_status_) publish_status_();
}

void Node::set_state(ServiceState s) {
  if (health_.state == s) return;
  if ((s == ServiceState::kReady || s == ServiceState::kRunning) && !middleware_moved_) {
    middleware_moved_ = true;  // on the loop's thread, its entities made
    middleware_threads_below_the_loop();
  }
  spdlog::info("{}: {} -> {}", service_, to_string(health_.state), to_string(s));
  health_.state = s;
  publish_status();
}

double Node::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

static_assert(fields::members_are<msg::ServiceHealth>({"version",
                                                       "publish_ns",
                                                       "service_state",
                                                       "clock",
                                                       "pid",
                                                       "host",
                                                       "last_seq",
                                                       "samples_in",
                                                       "samples_out",
                                                       "rejected",
                                                       "deadline_misses",
                                                       "fallbacks",
                                                       "uptime_s",
                                                       "undecodable_state",
                                                       "undecodable_truth",
                                                       "undecodable_plan",
                                                       "undecodable_command",
                                                       "undecodable_residue",
                                                       "undecodable_bound",
                                                       "undecodable_status",
                                                       "undecodable_estimate",
                                                       "undecodable_gust_report"}),
              "msg::ServiceHealth changed in the IDL: update Node::fill");

void Node::fill(msg::ServiceHealth& h) const {
  h.version(msg::kIdlVersion);
  h.publish_ns(wall_ns());
  h.service_state(static_cast<uint16_t>(health_.state));
  h.clock(static_cast<uint16_t>(clock_));
  h.pid(static_cast<uint32_t>(getpid()));
  std::array<char, 64> host{};
  gethostname(host.data(), host.size() - 1);
  h.host(host);
  h.last_seq(health_.last_seq);
  h.samples_in(health_.samples_in);
  h.samples_out(health_.samples_out);
  h.rejected(health_.rejected);
  h.deadline_misses(health_.deadline_misses);
  h.fallbacks(health_.fallbacks);
  h.uptime_s(uptime_s());
  const Participant& p = *participant_;
  h.undecodable_state(p.undecodable(TopicKind::kState));
  h.undecodable_truth(p.undecodable(TopicKind::kTruth));
  h.undecodable_plan(p.undecodable(TopicKind::kPlan));
  h.undecodable_command(p.undecodable(TopicKind::kCommand));
  h.undecodable_residue(p.undecodable(TopicKind::kResidue));
  h.undecodable_bound(p.undecodable(TopicKind::kBound));
  h.undecodable_estimate(p.undecodable(TopicKind::kEstimate));
  h.undecodable_gust_report(p.undecodable(TopicKind::kGustReport));
  h.undecodable_status(p.undecodable(TopicKind::kStatus));
}

}  // namespace gustguard::dds
