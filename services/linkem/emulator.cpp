#include "emulator.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "host.hpp"

namespace gustguard::linkem {

namespace {
constexpr std::int64_t kStatsPeriodNs = 1'000'000'000;  // [ns] the stats file is rewritten
constexpr std::int64_t kCutFilePollNs = 5'000'000;      // [ns] the control file is looked at

nlohmann::json ms_figures(const Histogram& h) {
  return {{"median", h.quantile(0.5) * 1e-6},
          {"p99", h.quantile(0.99) * 1e-6},
          {"max", h.max() * 1e-6},
          {"n", h.count()}};
}
}  // namespace

Emulator::Emulator(const Options& o) : o_(o), model_(o.link) {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGTERM, SIGINT, SIGHUP, SIGUSR1, SIGUSR2}) sigaddset(&set, s);
  sigprocmask(SIG_BLOCK, &set, nullptr);
  sfd_ = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
  if (sfd_ < 0) throw std::runtime_error(std::string("signalfd: ") + std::strerror(errno));
}

Emulator::~Emulator() {
  if (sfd_ >= 0) close(sfd_);
}

void Emulator::handle_signals() {
  signalfd_siginfo si{};
  while (read(sfd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
    const std::int64_t now = mono_ns();
    switch (si.ssi_signo) {
      case SIGUSR1:
        cuts_.cut(now, static_cast<std::int64_t>(o_.cut_for_s * 1e9));
        spdlog::info("SIGUSR1: cut the link{}", o_.cut_for_s > 0.0
                                                    ? fmt::format(" for {:.3f} s", o_.cut_for_s)
                                                    : std::string(" until SIGUSR2"));
        update_cut(now);  // from this moment: the cut's length is counted from here
        break;
      case SIGUSR2:
        cuts_.restore();
        spdlog::info("SIGUSR2: restore the link");
        update_cut(now);
        break;
      default:
        spdlog::info("signal {}: stopping", si.ssi_signo);
        stop_ = true;
    }
  }
}

void Emulator::update_cut(std::int64_t now) {
  const bool cut = cuts_.active(now);
  if (cut == cut_) return;
  refresh_counters();  // what happened so far belongs to the state that is ending
  cut_ = cut;
  if (cut) {
    ++counters_.cuts;
    cut_since_ns_ = now;
    spdlog::info("link cut at {:.3f} s", (now - t0_ns_) * 1e-9);
  } else {
    counters_.cut_s += (now - cut_since_ns_) * 1e-9;
    spdlog::info("link restored at {:.3f} s", (now - t0_ns_) * 1e-9);
  }
  on_cut_change(cut);
  write_stats(true);
}

void Emulator::write_stats(bool running) {
  if (o_.stats_file.empty()) return;
  const std::int64_t now = mono_ns();
  nlohmann::json j = {
      {"backend", name_},
      {"netns", o_.netns},
      {"dev", o_.dev},
      {"running", running},
      {"pid", getpid()},
      {"elapsed_s", (now - t0_ns_) * 1e-9},
      {"config",
       {{"delay_ms", o_.link.delay_ms},
        {"jitter_ms", o_.link.jitter_ms},
        {"loss_pct", o_.link.loss_pct},
        {"reorder", o_.link.reorder},
        {"seed", o_.link.seed},
        {"direction", o_.direction}}},
      {"cut_active", cut_},
      {"cuts", counters_.cuts},
      {"cut_s", counters_.cut_s + (cut_ ? (now - cut_since_ns_) * 1e-9 : 0.0)},
      {"queue_errors", counters_.queue_errors},
      {"max_held", counters_.max_held},
  };
  for (int i = 0; i < kDirections; ++i) {
    const DirectionCounters& c = counters_.dir[i];
    j[to_string(static_cast<Direction>(i))] = {{"emulated", o_.link.emulate[i]},
                                               {"packets", c.packets},
                                               {"bytes", c.bytes},
                                               {"delayed", c.delayed},
                                               {"dropped", c.dropped},
                                               {"cut", c.cut},
                                               {"passed", c.passed},
                                               {"hold_ms", ms_figures(c.hold)},
                                               {"late_ms", ms_figures(c.late)}};
  }
  const std::string tmp = o_.stats_file + ".tmp";
  {
    std::ofstream f(tmp);
    f << j.dump(2) << "\n";
    if (!f) {
      spdlog::warn("cannot write {}", tmp);
      return;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o_.stats_file, ec);
  if (ec) spdlog::warn("cannot rename {} to {}: {}", tmp, o_.stats_file, ec.message());
}

int Emulator::run() {
  setup();
  t0_ns_ = mono_ns();
  for (const auto& spec : o_.cut_specs) add_cut_spec(&cuts_, spec, t0_ns_);
  write_stats(true);
  if (!o_.ready_file.empty()) {
    std::ofstream(o_.ready_file) << getpid() << "\n";
  }
  spdlog::info("{} on {} in {}: delay {:.3f} ms, jitter {:.3f} ms ({}), loss {:.3f} %, {}", name_,
               o_.dev, o_.netns, o_.link.delay_ms, o_.link.jitter_ms,
               o_.link.reorder ? "may reorder" : "in order", o_.link.loss_pct, o_.direction);
  std::int64_t next_stats = t0_ns_ + kStatsPeriodNs, next_file = t0_ns_;
  while (!stop_) {
    std::int64_t now = mono_ns();
    if (!o_.cut_file.empty() && now >= next_file) {
      struct stat st {};
      cuts_.set_file_present(::stat(o_.cut_file.c_str(), &st) == 0);
      next_file = now + kCutFilePollNs;
    }
    update_cut(now);
    std::int64_t deadline = std::min(next_due_ns(), next_stats);
    if (const auto c = cuts_.next_change(now)) deadline = std::min(deadline, *c);
    if (!o_.cut_file.empty()) deadline = std::min(deadline, next_file);
    wait_and_work(deadline);
    if (mono_ns() >= next_stats) {
      refresh_counters();
      write_stats(true);
      next_stats += kStatsPeriodNs;
    }
  }
  if (cut_) counters_.cut_s += (mono_ns() - cut_since_ns_) * 1e-9;
  cut_ = false;
  refresh_counters();
  teardown();
  write_stats(false);
  for (int i = 0; i < kDirections; ++i) {
    const DirectionCounters& c = counters_.dir[i];
    if (!o_.link.emulate[i]) continue;
    spdlog::info(
        "{}: {} packets, {} delayed (hold median {:.3f} ms, p99 {:.3f} ms; late p99 {:.3f} ms), "
        "{} dropped, {} cut",
        to_string(static_cast<Direction>(i)), c.packets, c.delayed, c.hold.quantile(0.5) * 1e-6,
        c.hold.quantile(0.99) * 1e-6, c.late.quantile(0.99) * 1e-6, c.dropped, c.cut);
  }
  spdlog::info("{} cut(s), {:.3f} s cut; {} queue error(s); at most {} packets held",
               counters_.cuts, counters_.cut_s, counters_.queue_errors, counters_.max_held);
  return 0;
}

}  // namespace gustguard::linkem
