// The netem backend, for kernels that have sch_netem: the kernel delays and drops, this process
// only sets the qdiscs up (libs/linkem/netem.hpp), switches them to 100 % loss for a cut, reads
// their counters and removes them. a_to_b is the egress of --dev in --netns, b_to_a that of
// --peer-dev in --peer-netns. netem's jitter reorders packets (its queue is sorted by send time).
#include <poll.h>
#include <spdlog/spdlog.h>
#include <time.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>

#include "emulator.hpp"
#include "gustguard/linkem/netem.hpp"
#include "host.hpp"

namespace gustguard::linkem {

namespace {

std::string join(const Argv& a) {
  std::string s;
  for (const auto& w : a) s += (s.empty() ? "" : " ") + w;
  return s;
}

class NetemLink : public Emulator {
 public:
  explicit NetemLink(const Options& o) : Emulator(o) {
    name_ = "netem";
    if (o.link.emulate[static_cast<int>(Direction::kAtoB)]) {
      ends_.push_back({o.netns, o.dev});
      dir_of_.push_back(Direction::kAtoB);
    }
    if (o.link.emulate[static_cast<int>(Direction::kBtoA)]) {
      ends_.push_back({o.peer_netns, o.peer_dev});
      dir_of_.push_back(Direction::kBtoA);
    }
    made_.assign(ends_.size(), false);
    base_.resize(ends_.size());
  }
  ~NetemLink() override { teardown(); }

 protected:
  void setup() override {
    for (std::size_t i = 0; i < ends_.size(); ++i) {
      const auto& [ns, dev] = ends_[i];
      if (ns.empty() || dev.empty())
        throw std::runtime_error("netem: b_to_a needs --peer-netns and --peer-dev");
      for (const auto& cmd : netem_setup(ns, dev, o_.link)) {
        std::string out;
        if (run_command(cmd, &out) != 0) {
          teardown();
          throw std::runtime_error(join(cmd) + ": " + out);
        }
        made_[i] = true;  // the root qdisc: deleting it removes the rest
      }
    }
  }

  void teardown() override {
    for (std::size_t i = 0; i < made_.size(); ++i) {
      if (!made_[i]) continue;
      std::string out;
      if (run_command(netem_teardown(ends_[i].first, ends_[i].second), &out) != 0)
        spdlog::warn("netem teardown on {} in {}: {}", ends_[i].second, ends_[i].first, out);
      made_[i] = false;
    }
  }

  void wait_and_work(std::int64_t deadline_ns) override {
    const std::int64_t wait_ns = std::max<std::int64_t>(0, deadline_ns - mono_ns());
    pollfd fd{signal_fd(), POLLIN, 0};
    timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000),
                static_cast<long>(wait_ns % 1'000'000'000)};
    if (ppoll(&fd, 1, &ts, nullptr) > 0) handle_signals();
  }

  void on_cut_change(bool cut) override {
    for (std::size_t i = 0; i < ends_.size(); ++i) {
      std::string out;
      const Argv cmd = netem_change(ends_[i].first, ends_[i].second, o_.link, cut);
      if (run_command(cmd, &out) != 0) spdlog::error("{}: {}", join(cmd), out);
    }
  }

  std::int64_t next_due_ns() const override { return INT64_MAX; }

  // The kernel's counts: packets sent (delayed) and dropped; drops while cut count as cut.
  void refresh_counters() override {
    for (std::size_t i = 0; i < ends_.size(); ++i) {
      if (!made_[i]) continue;
      std::string out;
      run_command(netem_stats(ends_[i].first, ends_[i].second), &out);
      const NetemStats s = parse_netem_stats(out);
      if (!s.found) continue;
      DirectionCounters& c = counters_.dir[static_cast<int>(dir_of_[i])];
      const std::uint64_t new_drops = s.dropped - base_[i].dropped;
      if (cut_now())
        c.cut += new_drops;
      else
        c.dropped += new_drops;
      c.delayed = s.packets;
      c.bytes = s.bytes;
      c.packets = c.delayed + c.dropped + c.cut;
      base_[i] = s;
    }
  }

 private:
  std::vector<std::pair<std::string, std::string>> ends_;  // (namespace, device) per direction
  std::vector<Direction> dir_of_;
  std::vector<bool> made_;
  std::vector<NetemStats> base_;  // the counts last read
};

}  // namespace

std::unique_ptr<Emulator> make_netem(const Options& o) { return std::make_unique<NetemLink>(o); }

}  // namespace gustguard::linkem
