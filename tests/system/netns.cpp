#include "netns.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <thread>

namespace gg_system {

namespace {
const std::string& pair_script() {
  static const std::string s = source_path("deploy/netem/netns-pair.sh");
  return s;
}
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}
}  // namespace

std::string netns_unavailable() {
  if (geteuid() != 0) return "needs root (network namespaces, ip netns exec); not run as root";
  std::string out;
  if (run("command -v ip", &out) != 0 || run("ip netns list", &out) != 0)
    return "`ip netns` is not available: " + trimmed(out);
  return "";
}

std::vector<std::string> netns_list() {
  std::string out;
  run("ip netns list", &out);
  std::vector<std::string> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string name;
    if (ls >> name) v.push_back(name);
  }
  return v;
}

NetnsPair::NetnsPair(const std::string& tag, const std::string& prefix) {
  unavailable_ = netns_unavailable();
  if (!unavailable_.empty()) return;
  const std::string pid = std::to_string(getpid());
  a_ = prefix + pid + "-" + tag + "-a";
  b_ = prefix + pid + "-" + tag + "-b";
  dev_a_ = "ggv" + pid + tag + "a";  // <= 15 characters
  dev_b_ = "ggv" + pid + tag + "b";
  run(pair_script() + " reap " + prefix);  // leftovers of a test process that was killed
  std::string out;
  const int rc = run(pair_script() + " up " + a_ + " " + b_ + " --dev-a " + dev_a_ + " --dev-b " +
                         dev_b_ + " --addr-a " + kAddrA + "/24 --addr-b " + kAddrB + "/24",
                     &out);
  if (rc == 3) {
    unavailable_ = trimmed(out);
  } else if (rc != 0) {
    error_ = "netns-pair.sh up: " + trimmed(out);
  } else {
    made_ = true;
  }
}

NetnsPair::~NetnsPair() {
  if (made_) run(pair_script() + " down " + b_ + " " + a_);
}

long long NetnsPair::tx_bytes_a() const {
  std::string out;
  run("ip netns exec " + a_ + " cat /sys/class/net/" + dev_a_ + "/statistics/tx_bytes", &out);
  return std::atoll(out.c_str());
}

long long NetnsPair::rx_bytes_a() const {
  std::string out;
  run("ip netns exec " + a_ + " cat /sys/class/net/" + dev_a_ + "/statistics/rx_bytes", &out);
  return std::atoll(out.c_str());
}

std::string NetnsPair::multicast_groups(const std::string& ns) {
  std::string out;
  run("ip netns exec " + ns + " cat /proc/net/igmp", &out);
  std::istringstream in(out);
  std::string line, groups;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string g;
    if (line.rfind('\t', 0) == 0 && ls >> g && g != "010000E0") groups += g + " ";
  }
  return groups;
}

LinkEmulator::LinkEmulator(const NetnsPair& net, const std::vector<std::string>& args,
                           const fs::path& dir)
    : stats_(dir / "linkem-stats.json"), log_(dir / "linkem.log"), ns_(net.a()) {
  const fs::path ready = dir / "linkem.ready";
  std::error_code ec;
  fs::remove(ready, ec);
  std::vector<std::string> argv = {
      bin("gustguard-linkem"), "--netns",      net.a(),       "--dev", net.dev_a(), "--stats",
      stats_.string(),         "--ready-file", ready.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  child_ = std::make_unique<Child>(argv, log_);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!fs::exists(ready)) {
    const int rc = child_->wait(0.0);
    if (rc >= 0) {
      rc_ = rc;
      error_ = "gustguard-linkem exited " + std::to_string(rc) + ": " + log();
      return;
    }
    if (std::chrono::steady_clock::now() > end) {
      error_ = "gustguard-linkem not ready after 20 s: " + log();
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int LinkEmulator::stop() {
  if (rc_ >= 0) return rc_;
  child_->signal(SIGTERM);
  rc_ = child_->wait(20.0);
  return rc_;
}

nlohmann::json LinkEmulator::stats() const { return read_json(stats_); }
std::string LinkEmulator::log() const { return read_file(log_); }

std::string iptables_rules(const std::string& ns) {
  std::string out;
  run((ns.empty() ? std::string() : "ip netns exec " + ns + " ") + "iptables -w -S", &out);
  return out;
}

}  // namespace gg_system
