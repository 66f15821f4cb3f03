#include "top_monitor.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

namespace gustguard {

using dds::ServiceState;

// One best-effort reader and its counters.
struct TopMonitor::Tap {
  virtual ~Tap() = default;
  virtual void drain() = 0;
  virtual dds::fdds::Condition& condition() = 0;
  virtual int matched() const = 0;
  TopicStats st;
};

namespace {
template <class Msg, class PubSub>
struct TypedTap final : TopMonitor::Tap {
  TypedTap(dds::Participant& p, const char* topic) : reader(p, topic, dds::kMonitorProfile) {
    st.name = topic;
  }
  void drain() override {
    while (reader.take(m)) {
      ++st.total;
      ++st.window;
      st.last_publish_ns = m.hdr().publish_ns();
      st.last_seq = m.hdr().seq();
    }
  }
  dds::fdds::Condition& condition() override { return reader.condition(); }
  int matched() const override { return reader.matched(); }
  dds::Reader<Msg, PubSub> reader;
  Msg m;
};
}  // namespace

TopMonitor::TopMonitor(const dds::ServiceOptions& opt, const Options& to)
    : to_(to),
      node_("top", opt.domain, opt.clock),
      board_(node_.participant(), dds::service_names()) {
  auto& p = node_.participant();
  taps_.push_back(
      std::make_unique<TypedTap<msg::State, msg::StatePubSubType>>(p, dds::topic::kState));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Truth, msg::TruthPubSubType>>(p, dds::topic::kTruth));
  taps_.push_back(std::make_unique<TypedTap<msg::Plan, msg::PlanPubSubType>>(p, dds::topic::kPlan));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Command, msg::CommandPubSubType>>(p, dds::topic::kCommand));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Residue, msg::ResiduePubSubType>>(p, dds::topic::kResidue));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Bound, msg::BoundPubSubType>>(p, dds::topic::kBound));
  for (auto& t : taps_) node_.attach(t->condition());
  board_.attach(node_);
  dds::set_stop_handler([this] { node_.request_stop(); });
}

TopMonitor::~TopMonitor() = default;

void TopMonitor::print(double window_s) {
  const std::uint64_t now = dds::wall_ns();
  std::printf("%-20s %7s %10s %10s %12s %8s\n", "topic", "writers", "rate [Hz]", "samples",
              "last age[ms]", "last seq");
  for (auto& t : taps_) {
    const auto& s = t->st;
    const double age =
        s.last_publish_ns ? (static_cast<double>(now) - s.last_publish_ns) * 1e-6 : -1.0;
    std::printf("%-20s %7d %10.1f %10llu %12.1f %8lld\n", s.name.c_str(), t->matched(),
                s.window / window_s, static_cast<unsigned long long>(s.total), age, s.last_seq);
    t->st.window = 0;
  }
  std::printf("%-8s %-9s %-12s %7s %9s %10s %10s %8s %8s %9s %9s %9s\n", "service", "state", "host",
              "pid", "last seq", "in", "out", "rejected", "undecod", "deadline", "fallback",
              "status[s]");
  for (const auto& svc : dds::service_names()) {
    const auto h = board_.latest(svc);
    if (!h) {
      std::printf("%-8s %-9s\n", svc.c_str(), board_.matched(svc) ? "?" : "absent");
      continue;
    }
    std::string host(h->host().data(), h->host().size());
    host = host.substr(0, host.find('\0'));
    const std::uint64_t undecodable = h->undecodable_state() + h->undecodable_truth() +
                                      h->undecodable_plan() + h->undecodable_command() +
                                      h->undecodable_residue() + h->undecodable_bound() +
                                      h->undecodable_status();
    std::printf("%-8s %-9s %-12s %7u %9lld %10llu %10llu %8llu %8llu %9llu %9llu %9.1f\n",
                svc.c_str(), dds::to_string(static_cast<ServiceState>(h->service_state())),
                host.c_str(), h->pid(), static_cast<long long>(h->last_seq()),
                static_cast<unsigned long long>(h->samples_in()),
                static_cast<unsigned long long>(h->samples_out()),
                static_cast<unsigned long long>(h->rejected()),
                static_cast<unsigned long long>(undecodable),
                static_cast<unsigned long long>(h->deadline_misses()),
                static_cast<unsigned long long>(h->fallbacks()),
                (static_cast<double>(now) - h->publish_ns()) * 1e-9);
  }
  std::printf("\n");
  std::fflush(stdout);
}

int TopMonitor::run() {
  int printed = 0;
  auto last = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration<double>(to_.interval_s);
  while (node_.wait(std::chrono::milliseconds(50))) {
    for (auto& t : taps_) t->drain();
    board_.poll();
    const auto now = std::chrono::steady_clock::now();
    if (now - last >= interval) {
      print(std::chrono::duration<double>(now - last).count());
      last = now;
      if (to_.count > 0 && ++printed >= to_.count) break;
    }
  }
  return 0;
}

}  // namespace gustguard
