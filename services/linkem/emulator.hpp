#pragma once
// gustguard-linkem's two backends and what they share: the options, the signals (stop, cut,
// restore), the cut state, the counters and the stats file.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gustguard/linkem/link_model.hpp"

namespace gustguard::linkem {

struct Options {
  std::string netns, dev;            // namespace a and its end of the veth
  std::string peer_netns, peer_dev;  // namespace b and its end (netem's b_to_a only)
  std::string direction = "both";    // both | a_to_b | b_to_a
  LinkConfig link;
  std::vector<std::string> cut_specs;  // AT:FOR [s] after the start
  double cut_for_s = 0.0;              // [s] a SIGUSR1 cut lasts this long; 0: until SIGUSR2
  std::string cut_file;                // the link is cut while this file exists
  std::string backend = "auto";        // auto | nfqueue | netem
  int queue_num = 7;
  std::string iptables = "auto";  // or the command: iptables, iptables-legacy
  std::string stats_file, ready_file;
  int rt_priority = 0;  // SCHED_FIFO priority, 0: normal
};

class Emulator {
 public:
  explicit Emulator(const Options& o);
  virtual ~Emulator();
  // Sets up, runs until SIGTERM/SIGINT/SIGHUP (or until the parent dies), tears down. Returns the
  // exit code; throws std::runtime_error if it could not set up (after undoing what it did).
  int run();

 protected:
  virtual void setup() = 0;     // throws, having undone its own part
  virtual void teardown() = 0;  // never throws; safe after a partial setup
  // One wait of the loop, until `deadline_ns` at the latest (or until a signal). Handles the
  // packets that came and releases the due ones.
  virtual void wait_and_work(std::int64_t deadline_ns) = 0;
  virtual void on_cut_change(bool cut) = 0;
  virtual std::int64_t next_due_ns() const = 0;  // INT64_MAX if nothing held
  virtual void refresh_counters() {}             // netem: read the kernel's counts

  bool cut_now() const { return cut_; }
  int signal_fd() const { return sfd_; }
  void handle_signals();  // reads the signalfd

  Options o_;
  const char* name_ = "?";
  LinkModel model_;
  CutControl cuts_;
  Counters counters_;
  std::int64_t t0_ns_ = 0;

 private:
  void update_cut(std::int64_t now_ns);
  void write_stats(bool running);
  int sfd_ = -1;
  bool stop_ = false, cut_ = false;
  std::int64_t cut_since_ns_ = 0;
};

std::unique_ptr<Emulator> make_nfqueue(const Options& o);
std::unique_ptr<Emulator> make_netem(const Options& o);

}  // namespace gustguard::linkem
