#include "gustguard/dds/journal.hpp"

#include <spdlog/spdlog.h>
#include <sys/syscall.h>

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

}  // namespace gustguard::dds
