// getrusage for the whole process: the kernel's answer, except on a thread inside a
// QuietIpoptClock scope (ipopt_clock.hpp). The definition in the executable takes precedence over
// glibc's for libipopt's calls (ELF symbol interposition); glibc's own internal calls are not
// affected. The answer inside the scope: ru_utime is the monotonic clock (vDSO, about 25 ns),
// every other field zero. Ipopt then reports wall time as CPU time in its timing statistics and
// its max_cpu_time becomes a wall-clock limit; nothing else in Ipopt reads them.
#include "gustguard/nmpc/ipopt_clock.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cstring>

namespace gustguard::nmpc::detail {
namespace {
thread_local int quiet_depth = 0;
thread_local long quiet_calls = 0;
}  // namespace

QuietIpoptClock::QuietIpoptClock(bool on) : on_(on) {
  if (on_) ++quiet_depth;
}
QuietIpoptClock::~QuietIpoptClock() {
  if (on_) --quiet_depth;
}
long quiet_rusage_calls() { return quiet_calls; }

}  // namespace gustguard::nmpc::detail

extern "C" int getrusage(__rusage_who_t who, struct rusage* usage) noexcept {
  using namespace gustguard::nmpc::detail;
  if (quiet_depth > 0 && who == RUSAGE_SELF && usage != nullptr) {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    std::memset(usage, 0, sizeof *usage);
    usage->ru_utime.tv_sec = ts.tv_sec;
    usage->ru_utime.tv_usec = ts.tv_nsec / 1000;
    ++quiet_calls;
    return 0;
  }
  return static_cast<int>(syscall(SYS_getrusage, who, usage));
}
