#include "gustguard/dds/run/realtime.hpp"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace gustguard::dds {

namespace {

void set_nice(int nice) {
  // Before any thread exists: Linux keeps a nice value per thread, new threads inherit it.
  if (setpriority(PRIO_PROCESS, 0, nice) != 0) {
    spdlog::warn("nice {} refused ({})", nice, std::strerror(errno));
  } else {
    spdlog::info("nice {}", nice);
  }
}

void set_fifo_priority(int priority) {
  // Before any thread exists: Fast DDS's threads inherit the policy of this one.
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    spdlog::warn("SCHED_FIFO {} refused ({}): running at normal priority", priority,
                 std::strerror(errno));
  } else {
    spdlog::info("SCHED_FIFO priority {}", priority);
  }
}

// launch.sh --pin restricts the control services to a CPU each: say where this one runs.
void log_cpu_affinity() {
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

void lock_memory() {
  // No page faults in the loop: the host reclaims cold pages of idle-looking processes.
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    spdlog::warn("mlockall refused ({}): pages may be faulted in mid-run", std::strerror(errno));
  }
}

}  // namespace

void apply_realtime_settings(const ServiceOptions& opt) {
  if (opt.nice != 0) set_nice(opt.nice);
  if (opt.rt_priority > 0) set_fifo_priority(opt.rt_priority);
  log_cpu_affinity();
  if (opt.rt_priority > 0 || opt.lock_memory) lock_memory();
}

}  // namespace gustguard::dds
