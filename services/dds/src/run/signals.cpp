#include "gustguard/dds/run/signals.hpp"

#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

namespace gustguard::dds {

namespace {
std::mutex g_mutex;
std::function<void()> g_stop;
std::atomic<bool> g_signalled{false};

// The launcher (GUSTGUARD_PARENT_PID): when it is gone, nobody supervises this service any more
// and it stops as on SIGTERM. 0: no launcher to watch.
pid_t g_parent = 0;
bool g_parent_is_ppid = false;  // started by the launcher itself (exec chains keep the pid)

void watch_parent() {
  const char* v = std::getenv("GUSTGUARD_PARENT_PID");
  if (v == nullptr || *v == '\0') return;
  char* end = nullptr;
  const long p = std::strtol(v, &end, 10);
  if (*end != '\0' || p <= 1) {
    spdlog::warn("GUSTGUARD_PARENT_PID='{}' is not a process id: not watched", v);
    return;
  }
  g_parent = static_cast<pid_t>(p);
  g_parent_is_ppid = getppid() == g_parent;
}

bool parent_gone() {
  if (g_parent == 0) return false;
  // A child of the launcher is re-parented when it dies; otherwise the pid itself is asked (a
  // reused pid would go unnoticed, which only costs the watch).
  if (g_parent_is_ppid) return getppid() != g_parent;
  return kill(g_parent, 0) != 0 && errno == ESRCH;
}

void request_stop() {
  g_signalled.store(true);
  std::lock_guard<std::mutex> l(g_mutex);
  if (g_stop) g_stop();
}

// SIGINT/SIGTERM are blocked in every thread (set before any DDS thread exists, so they inherit
// the mask) and taken here: the stop request then runs in a normal thread context. The launcher
// is looked at between signals, every 100 ms. Once it is gone the service has kLauncherGoneLimit
// to stop cleanly and is then ended: nobody supervises it, and a starved process (the logger at
// nice 19 on a loaded machine) could otherwise fly on for seconds. log.db stays consistent
// (SQLite commits atomically); the outputs can be rebuilt from it.
constexpr auto kLauncherGoneLimit = std::chrono::milliseconds(700);
// With the launcher gone, the teardown watchdog's limit (teardown_begins): the signal thread that
// enforces kLauncherGoneLimit has ended by then, and Fast DDS's writer-deletion hang (when every
// peer stopped at the same moment, as they all do when the launcher dies) would otherwise keep
// the process for the full kTeardownLimit.
constexpr auto kLauncherGoneTeardownLimit = std::chrono::milliseconds(500);
std::atomic<bool> g_launcher_gone{false};

void signal_thread(sigset_t set) {
  const timespec poll{0, 100'000'000};  // [s, ns]
  std::chrono::steady_clock::time_point gone_at{};
  bool gone = false;
  for (;;) {
    const int sig = g_parent != 0 ? sigtimedwait(&set, nullptr, &poll) : sigwaitinfo(&set, nullptr);
    if (sig < 0) {
      if (!gone && parent_gone()) {
        gone = true;
        g_launcher_gone.store(true);
        gone_at = std::chrono::steady_clock::now();
        spdlog::warn("the launcher (pid {}) is gone: stopping", g_parent);
        request_stop();
      } else if (gone && std::chrono::steady_clock::now() - gone_at > kLauncherGoneLimit) {
        spdlog::error(
            "still running {} ms after the launcher went: exiting now",
            std::chrono::duration_cast<std::chrono::milliseconds>(kLauncherGoneLimit).count());
        spdlog::default_logger()->flush();
        std::fflush(nullptr);
        _exit(1);
      }
      continue;
    }
    if (sig == SIGUSR2) return;  // our own wake-up at exit
    spdlog::info("signal {}: stopping", sig);
    request_stop();
  }
}
}  // namespace

void set_stop_handler(std::function<void()> f) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_stop = std::move(f);
  if (g_signalled.load() && g_stop) g_stop();
}

bool stop_signalled() { return g_signalled.load(); }

namespace {
// The teardown watchdog (signals.hpp, teardown_begins).
std::mutex g_td_mutex;
std::condition_variable g_td_cv;
bool g_td_done = false;
std::thread g_td_thread;
}  // namespace

void teardown_begins(int rc) {
  std::lock_guard<std::mutex> l(g_td_mutex);
  if (g_td_thread.joinable()) return;
  g_td_thread = std::thread([rc] {
    std::unique_lock<std::mutex> lk(g_td_mutex);
    // The limit shortens if the launcher goes during the teardown (the signal thread sees it).
    const auto start = std::chrono::steady_clock::now();
    std::chrono::milliseconds limit = kTeardownLimit;
    for (;;) {
      limit = g_launcher_gone.load() ? kLauncherGoneTeardownLimit : kTeardownLimit;
      const auto left = limit - (std::chrono::steady_clock::now() - start);
      if (left <= std::chrono::nanoseconds::zero()) break;
      const auto slice = std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(50));
      if (g_td_cv.wait_for(lk, slice, [] { return g_td_done; })) return;
    }
    spdlog::error("deleting the DDS entities took more than {} s: exiting without them ({})",
                  std::chrono::duration<double>(limit).count(), rc);
    spdlog::default_logger()->flush();
    std::fflush(nullptr);
    if (const char* v = std::getenv("GUSTGUARD_TEARDOWN_STACKS"); v != nullptr && *v == '1') {
      // For finding the cause (architecture.md, "Tests"): every thread's stack, into the log.
      const std::string cmd = "gdb -p " + std::to_string(getpid()) +
                              " -batch -ex 'thread apply all bt' 1>&2 2>/dev/null";
      if (std::system(cmd.c_str()) != 0) spdlog::error("gdb could not print the stacks");
      std::fflush(nullptr);
    }
    _exit(rc);
  });
}

std::thread start_signal_thread() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  watch_parent();
  return std::thread(signal_thread, set);
}

void stop_signal_thread(std::thread& t) {
  pthread_kill(t.native_handle(), SIGUSR2);
  t.join();
}

void teardown_ends() {
  {
    std::lock_guard<std::mutex> l(g_td_mutex);
    g_td_done = true;
  }
  g_td_cv.notify_all();
  if (g_td_thread.joinable()) g_td_thread.join();
}

}  // namespace gustguard::dds
