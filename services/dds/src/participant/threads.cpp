#include "gustguard/dds/participant/threads.hpp"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace gustguard::dds {

void journal_thread_to_normal_priority() {
  // A thread of a SCHED_FIFO service inherits its class and its CPU: both are the loop's.
  sched_param sp{};
  sp.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp) != 0)
    spdlog::warn("journal: cannot leave the service's scheduling class");
  // Nice 0 whatever the service's (Linux keeps a nice value per thread).
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  if (getpriority(PRIO_PROCESS, tid) > 0) setpriority(PRIO_PROCESS, tid, 0);
  cpu_set_t all;
  CPU_ZERO(&all);
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  for (long c = 0; c < n && c < CPU_SETSIZE; ++c) CPU_SET(static_cast<int>(c), &all);
  // Any CPU: the loop's own CPU only when the others are busier (taskset pinned the service).
  if (pthread_setaffinity_np(pthread_self(), sizeof all, &all) != 0)
    spdlog::debug("journal: stays on the service's CPUs");
}

int middleware_threads_below_the_loop() {
  int policy = 0;
  sched_param own{};
  if (pthread_getschedparam(pthread_self(), &policy, &own) != 0 || policy != SCHED_FIFO) return 0;
  const auto self = static_cast<pid_t>(syscall(SYS_gettid));
  cpu_set_t all;
  CPU_ZERO(&all);
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  for (long c = 0; c < n && c < CPU_SETSIZE; ++c) CPU_SET(static_cast<int>(c), &all);
  int moved = 0, refused = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    char* end = nullptr;
    const long tid = std::strtol(e.path().filename().c_str(), &end, 10);
    if (end == nullptr || *end != '\0' || tid <= 0 || tid == self) continue;
    if (sched_getscheduler(static_cast<pid_t>(tid)) != SCHED_FIFO) continue;
    sched_param rr{};
    rr.sched_priority = std::max(1, own.sched_priority - 1);
    if (sched_setscheduler(static_cast<pid_t>(tid), SCHED_RR, &rr) != 0) {
      ++refused;
      continue;
    }
    sched_setaffinity(static_cast<pid_t>(tid), sizeof all, &all);
    ++moved;
  }
  spdlog::info("{} middleware threads to SCHED_RR {} on any CPU, below the loop's SCHED_FIFO {}{}",
               moved, std::max(1, own.sched_priority - 1), own.sched_priority,
               refused > 0 ? fmt::format(" ({} refused)", refused) : std::string());
  return moved;
}

}  // namespace gustguard::dds
