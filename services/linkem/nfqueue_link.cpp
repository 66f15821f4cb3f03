// The NFQUEUE backend: iptables sends the UDP packets that cross the veth (OUTPUT -o dev: a_to_b;
// INPUT -i dev: b_to_a) to a netlink queue; this process holds each until its release time and
// then accepts it, or drops it. Only namespace a's rules change, in a chain of their own.
#include <arpa/inet.h>  // before <linux/netfilter.h> (libnetfilter_queue's headers need it)
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <time.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "emulator.hpp"
#include "host.hpp"

namespace gustguard::linkem {

namespace {

constexpr std::uint32_t kQueueMaxLen = 65536;     // [packets] the kernel may hold for us
constexpr unsigned int kSocketBuffer = 8u << 20;  // [B] netlink receive buffer
constexpr int kCopyBytes = 28;                    // IPv4 + UDP headers: enough to count bytes

class NfqueueLink : public Emulator {
 public:
  explicit NfqueueLink(const Options& o)
      : Emulator(o), chain_("GG-LINKEM-" + std::to_string(o.queue_num)) {
    name_ = "nfqueue";
  }
  ~NfqueueLink() override { teardown(); }

 protected:
  void setup() override {
    h_ = nfq_open();
    if (h_ == nullptr)
      throw std::runtime_error(std::string("nfq_open: ") + std::strerror(errno) +
                               " (needs root and the kernel's nfnetlink_queue)");
    nfq_unbind_pf(h_, AF_INET);  // older kernels need it before bind; a no-op on newer ones
    if (nfq_bind_pf(h_, AF_INET) < 0) fail("nfq_bind_pf");
    qh_ = nfq_create_queue(h_, static_cast<std::uint16_t>(o_.queue_num), &NfqueueLink::on_packet,
                           this);
    if (qh_ == nullptr)
      fail("nfq_create_queue " + std::to_string(o_.queue_num) +
           " (another emulator in this namespace? --queue-num)");
    if (nfq_set_mode(qh_, NFQNL_COPY_PACKET, kCopyBytes) < 0) fail("nfq_set_mode");
    if (nfq_set_queue_maxlen(qh_, kQueueMaxLen) < 0) fail("nfq_set_queue_maxlen");
    nfnl_rcvbufsiz(nfq_nfnlh(h_), kSocketBuffer);
    fd_ = nfq_fd(h_);
    remove_rules(true);  // a killed emulator's chain in this namespace
    // --queue-bypass: should this process die without cleaning up (SIGKILL), packets pass
    // undelayed instead of being dropped by a queue nobody reads.
    ipt({"-N", chain_});
    chain_made_ = true;
    ipt({"-A", chain_, "-j", "NFQUEUE", "--queue-num", std::to_string(o_.queue_num),
         "--queue-bypass"});
    for (const auto& j : jumps()) {
      auto a = j;
      a.insert(a.begin(), "-I");
      ipt(a);
      jumps_made_ = true;
    }
  }

  void teardown() override {
    if (h_ == nullptr) return;
    remove_rules(false);
    // What the kernel queued before the rules went, then what we hold: let it all through
    // (a packet that had left before the stop arrives).
    drain_pending();
    for (const auto& p : held_.pop_all()) release(p, mono_ns());
    if (qh_ != nullptr) nfq_destroy_queue(qh_);
    nfq_close(h_);
    qh_ = nullptr;
    h_ = nullptr;
  }

  void wait_and_work(std::int64_t deadline_ns) override {
    std::int64_t now = mono_ns();
    release_due(now);
    const std::int64_t wait_ns =
        std::max<std::int64_t>(0, std::min(next_due_ns(), deadline_ns) - now);
    pollfd fds[2] = {{fd_, POLLIN, 0}, {signal_fd(), POLLIN, 0}};
    timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000),
                static_cast<long>(wait_ns % 1'000'000'000)};
    const int n = ppoll(fds, 2, &ts, nullptr);
    if (n < 0 && errno != EINTR) throw std::runtime_error(std::string("ppoll: ") + strerror(errno));
    if (n > 0 && (fds[1].revents & POLLIN)) handle_signals();
    if (n > 0 && (fds[0].revents & POLLIN)) read_packets();
    release_due(mono_ns());
  }

  void on_cut_change(bool) override {}
  std::int64_t next_due_ns() const override {
    const auto r = held_.next_release();
    return r ? *r : INT64_MAX;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    const std::string e = std::strerror(errno);
    teardown();
    throw std::runtime_error(what + ": " + e);
  }

  std::vector<std::vector<std::string>> jumps() const {
    std::vector<std::vector<std::string>> j;
    if (o_.link.emulate[static_cast<int>(Direction::kAtoB)])
      j.push_back({"OUTPUT", "-o", o_.dev, "-p", "udp", "-j", chain_});
    if (o_.link.emulate[static_cast<int>(Direction::kBtoA)])
      j.push_back({"INPUT", "-i", o_.dev, "-p", "udp", "-j", chain_});
    return j;
  }

  void ipt(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {o_.iptables, "-w"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    if (run_command(argv, &out) != 0) {
      std::string cmd;
      for (const auto& a : argv) cmd += a + " ";
      teardown();
      throw std::runtime_error(cmd + "failed: " + out);
    }
  }

  // Every jump to our chain in INPUT and OUTPUT (whatever its match), then the chain itself.
  void remove_rules(bool leftovers) {
    if (!leftovers && !chain_made_) return;
    int removed = 0;
    for (const char* builtin : {"INPUT", "OUTPUT"}) {
      std::string out;
      if (run_command({o_.iptables, "-w", "-S", builtin}, &out) != 0) continue;
      std::istringstream in(out);
      for (std::string line; std::getline(in, line);) {
        if (line.find("-j " + chain_) == std::string::npos || line.rfind("-A ", 0) != 0) continue;
        std::vector<std::string> argv = {o_.iptables, "-w", "-D"};
        std::istringstream ls(line.substr(3));
        for (std::string w; ls >> w;) argv.push_back(w);
        if (run_command(argv) == 0) ++removed;
      }
    }
    std::string out;
    const bool had_chain = run_command({o_.iptables, "-w", "-S", chain_}, &out) == 0;
    if (had_chain) {
      run_command({o_.iptables, "-w", "-F", chain_});
      if (run_command({o_.iptables, "-w", "-X", chain_}, &out) != 0)
        spdlog::warn("cannot delete chain {}: {}", chain_, out);
    }
    if (leftovers && (had_chain || removed > 0))
      spdlog::warn("removed a previous emulator's chain {} ({} jump(s)) in {}", chain_, removed,
                   o_.netns);
    chain_made_ = jumps_made_ = false;
  }

  void read_packets() {
    alignas(8) static char buf[1 << 16];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        nfq_handle_packet(h_, buf, static_cast<int>(n));
        continue;
      }
      if (n < 0 && errno == ENOBUFS) {
        // The kernel could not hand us packets; with queue-bypass they passed or were dropped
        // by the kernel, not by us: counted apart.
        ++counters_.queue_errors;
        continue;
      }
      break;
    }
    counters_.max_held = std::max(counters_.max_held, held_.size());
  }

  void drain_pending() {
    draining_ = true;
    read_packets();
    draining_ = false;
  }

  static int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* self) {
    return static_cast<NfqueueLink*>(self)->packet(nfa);
  }

  int packet(nfq_data* nfa) {
    const nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
    if (ph == nullptr) return 0;
    const std::uint32_t id = ntohl(ph->packet_id);
    if (draining_) return nfq_set_verdict(qh_, id, NF_ACCEPT, 0, nullptr);
    unsigned char* data = nullptr;
    const int len = nfq_get_payload(nfa, &data);
    const std::uint32_t bytes = len >= 4 ? (data[2] << 8 | data[3]) : 0u;  // IPv4 total length
    const Direction d = ph->hook == NF_INET_LOCAL_IN ? Direction::kBtoA : Direction::kAtoB;
    const std::int64_t now = mono_ns();
    const Decision dec = model_.decide(d, now, cut_now());
    counters_.count(d, dec.fate, bytes);
    switch (dec.fate) {
      case Fate::kHold:
        held_.push(dec.release_ns, id, d, now);
        return 0;
      case Fate::kPass:
        return nfq_set_verdict(qh_, id, NF_ACCEPT, 0, nullptr);
      case Fate::kDrop:
      case Fate::kCut:
        return nfq_set_verdict(qh_, id, NF_DROP, 0, nullptr);
    }
    return 0;
  }

  void release(const HoldQueue::Held& p, std::int64_t now) {
    nfq_set_verdict(qh_, p.id, NF_ACCEPT, 0, nullptr);
    DirectionCounters& c = counters_.dir[static_cast<int>(p.dir)];
    ++c.delayed;
    c.hold.add(now - p.arrival_ns);
    c.late.add(now - p.release_ns);
  }

  void release_due(std::int64_t now) {
    for (const auto& p : held_.pop_due(now)) release(p, now);
  }

  std::string chain_;
  nfq_handle* h_ = nullptr;
  nfq_q_handle* qh_ = nullptr;
  int fd_ = -1;
  bool chain_made_ = false, jumps_made_ = false, draining_ = false;
  HoldQueue held_;
};

}  // namespace

std::unique_ptr<Emulator> make_nfqueue(const Options& o) {
  return std::make_unique<NfqueueLink>(o);
}

}  // namespace gustguard::linkem
