#include "gustguard/dds/run/service_main.hpp"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/schemes.hpp"
#include "gustguard/scheme/run_key.hpp"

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
// The teardown watchdog (service_main.hpp, teardown_begins).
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

int service_main(const std::string& name, int argc, char** argv, CLI::App& app, ServiceOptions& opt,
                 const std::function<int(ServiceOptions&)>& run, bool need_scenario) {
  auto* sc = app.add_option("--scenario", opt.scenario_path, "scenario YAML file");
  if (need_scenario) sc->required();
  app.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--clock", opt.clock_name, "lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--log-level", opt.log_level, "trace, debug, info, warn, error, off");
  app.add_option(
         "--rt-priority", opt.rt_priority,
         "SCHED_FIFO priority 1..99 for every thread (realtime runs on a loaded host; 0: off)")
      ->check(CLI::Range(0, 99));
  app.add_option("--nice", opt.nice,
                 "nice value -20..19 for every thread (19: a service off the control path "
                 "yields its core to the others)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--workers", opt.workers,
                 "NMPC workers of the run: 1, or 2 with a standby (gustguard-nmpc --standby)")
      ->check(CLI::Range(1, 2));
  app.add_flag("--lock-memory", opt.lock_memory,
               "mlockall: no page faults mid-run (implied by --rt-priority)");
  bool check_only = false;
  app.add_flag("--check-config", check_only,
               "check the options, the scenario and the QoS profile this service would use, "
               "then exit (0: it would run, 2: it would refuse; no DDS entity is made)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(opt.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + name + "] [%^%l%$] %v");
  opt.clock = parse_clock(opt.clock_name);
  if (!opt.scenario_path.empty()) {
    try {
      opt.scenario = scenario::load_scenario(opt.scenario_path);
      // The services host the stages of a StagedScheme; the scheme table says which schemes
      // (scenario/schemes.hpp: distributable), the others run in-process only.
      if (!scenario::scheme_info(opt.scenario).distributable) {
        std::fprintf(stderr,
                     "%s: %s: scheme '%s' runs in-process only (gustguard-sim); the services "
                     "run %s\n",
                     name.c_str(), opt.scenario_path.c_str(),
                     opt.scenario.controller.scheme.c_str(),
                     scenario::schemes_with(&scenario::SchemeInfo::distributable).c_str());
        return 2;
      }
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      // Not a ConfigError: still this file's fault, never a crash.
      std::fprintf(stderr, "%s: %s: %s\n", name.c_str(), opt.scenario_path.c_str(), e.what());
      return 2;
    }
    require_dds_security(opt.scenario.security.dds);
  }
  try {
    // The run key (docs/security.md): a malformed one is bad input, before anything starts.
    (void)scheme::RunKey::from_env();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
  if (check_only) {
    try {
      checked_participant_qos();
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
      return 2;
    }
    return 0;
  }

  if (opt.nice != 0) {
    // Before any thread exists: Linux keeps a nice value per thread, new threads inherit it.
    if (setpriority(PRIO_PROCESS, 0, opt.nice) != 0) {
      spdlog::warn("nice {} refused ({})", opt.nice, std::strerror(errno));
    } else {
      spdlog::info("nice {}", opt.nice);
    }
  }
  if (opt.rt_priority > 0) {
    // Before any thread exists: Fast DDS's threads inherit the policy of this one.
    sched_param sp{};
    sp.sched_priority = opt.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      spdlog::warn("SCHED_FIFO {} refused ({}): running at normal priority", opt.rt_priority,
                   std::strerror(errno));
    } else {
      spdlog::info("SCHED_FIFO priority {}", opt.rt_priority);
    }
  }

  {
    // launch.sh --pin restricts the control services to a CPU each: say where this one runs.
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    if (sched_getaffinity(0, sizeof cpus, &cpus) == 0 && CPU_COUNT(&cpus) < online) {
      std::string list;
      for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (CPU_ISSET(c, &cpus)) list += (list.empty() ? "" : ",") + std::to_string(c);
      }
      spdlog::info("CPU affinity {} (of {} online)", list, online);
    }
  }

  if (opt.rt_priority > 0 || opt.lock_memory) {
    // No page faults in the loop: the host reclaims cold pages of idle-looking processes.
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      spdlog::warn("mlockall refused ({}): pages may be faulted in mid-run", std::strerror(errno));
    }
  }

  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  watch_parent();
  std::thread sig(signal_thread, set);

  int rc = 0;
  try {
    rc = run(opt);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    rc = 1;
  }
  set_stop_handler({});
  pthread_kill(sig.native_handle(), SIGUSR2);
  sig.join();
  {
    std::lock_guard<std::mutex> l(g_td_mutex);
    g_td_done = true;
  }
  g_td_cv.notify_all();
  if (g_td_thread.joinable()) g_td_thread.join();
  return rc;
}

}  // namespace gustguard::dds
