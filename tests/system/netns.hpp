#pragma once
// "Two hosts" on one machine for the system and fault tests: two network namespaces joined by a
// veth pair (deploy/netem/netns-pair.sh, which the latency experiment uses too), and the link
// emulator (gustguard-linkem) on that veth. Root and `ip netns` needed: unavailable() says why
// not, for GTEST_SKIP.
#include <sys/types.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "system_helpers.hpp"

namespace gg_system {

inline constexpr const char* kAddrA = "198.51.100.1";  // namespace a's end of the veth
inline constexpr const char* kAddrB = "198.51.100.2";  // namespace b's

// Why this process cannot make namespaces (not root, no `ip netns`), or "" if it can.
std::string netns_unavailable();
std::vector<std::string> netns_list();

// Two namespaces "<prefix><pid>-<tag>-a|b", each with lo up and one end of a veth pair,
// 198.51.100.1/24 in a and .2/24 in b. Removed (with any process in them) by the destructor;
// the constructor also removes the namespaces of earlier test processes (same prefix) that no
// longer exist.
class NetnsPair {
 public:
  explicit NetnsPair(const std::string& tag, const std::string& prefix = "gg-mh-");
  ~NetnsPair();
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  const std::string& unavailable() const { return unavailable_; }  // non-empty: skip
  const std::string& error() const { return error_; }              // non-empty: fail
  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& dev_a() const { return dev_a_; }
  const std::string& dev_b() const { return dev_b_; }
  // Bytes sent from / received by a's end of the veth (everything that crossed "the hosts").
  long long tx_bytes_a() const;
  long long rx_bytes_a() const;
  // An IPv4 multicast group joined in namespace `ns` other than all-hosts (224.0.0.1).
  static std::string multicast_groups(const std::string& ns);

 private:
  std::string a_, b_, dev_a_, dev_b_, unavailable_, error_;
  bool made_ = false;
};

// In a test body: `net`, the namespace pair of the test case ("gg-lk-<pid>-<tag>-a|b"), or
// GTEST_SKIP with the reason there is none; `why_not` is the test's own prerequisites ("" if met).
#define GG_NETNS_PAIR_OR_SKIP(net, tag, why_not)                               \
  if (const std::string why_ = (why_not); !why_.empty()) GTEST_SKIP() << why_; \
  gg_system::NetnsPair net(tag, "gg-lk-");                                     \
  if (!net.unavailable().empty()) GTEST_SKIP() << net.unavailable();           \
  ASSERT_TRUE(net.error().empty()) << net.error()

// gustguard-linkem on a's end of the pair's veth, started with `args` (--delay-ms ...); waits
// for its ready file. Stopped (SIGTERM) by stop() or the destructor.
class LinkEmulator {
 public:
  LinkEmulator(const NetnsPair& net, const std::vector<std::string>& args, const fs::path& dir);
  const std::string& error() const { return error_; }  // non-empty: it did not come up
  void signal(int sig) { child_->signal(sig); }
  int stop();                    // SIGTERM and wait; its exit code
  nlohmann::json stats() const;  // the stats file as it is now
  std::string log() const;
  std::string ns() const { return ns_; }

 private:
  fs::path stats_, log_;
  std::string ns_, error_;
  std::unique_ptr<Child> child_;
  int rc_ = -1;
};

// The rules of namespace `ns` (iptables -S), or of this process's own namespace if ns is "".
std::string iptables_rules(const std::string& ns);

}  // namespace gg_system
