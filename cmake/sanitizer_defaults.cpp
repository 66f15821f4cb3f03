// Linked into every executable of a sanitizer build (GUSTGUARD_SANITIZE; docs/architecture.md,
// "Sanitizer builds"): the runtime options and suppressions the project's code needs with the
// Debian libraries it links, so that a test, a service started by launch.sh and a hand-started
// one all run with the same ones. Each names why; nothing of the project's own code is
// suppressed. The environment's ASAN_OPTIONS etc. still override these.
#if defined(__SANITIZE_THREAD__)
#include <pthread.h>
#include <time.h>
#endif

extern "C" {

// Fast DDS 2.9.1 deletes some objects through a base pointer of another size (seen in its
// participant teardown): a new_delete_type_mismatch report in the library, not ours.
const char* __asan_default_options() {
  return "new_delete_type_mismatch=0:detect_leaks=1:abort_on_error=0:exitcode=66";
}
const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
const char* __tsan_default_options() { return "halt_on_error=1:second_deadlock_stack=1"; }

// glibc's tzset() runs under a lock of its own (not a pthread mutex, so invisible to TSan):
// spdlog's localtime on one thread and the participant's on another are serialised by it.
// Lock-order inversions with a frame in Fast DDS: once TSan sees its timed locks (below) it
// reports cycles among the library's own discovery, history and security locks (PDP/EDP
// proxies, WriterHistory, SecurityManager; both mutexes of every report seen are the library's).
// Data races are not suppressed anywhere but in tzset.
const char* __tsan_default_suppressions() {
  return "race:tzset_internal\n"
         "deadlock:libfastrtps.so\n";
}

// Leaks that are the libraries' own, held until exit by singletons.
const char* __lsan_default_suppressions() {
  return "leak:libfastrtps.so\n"
         "leak:libfastcdr.so\n"
         "leak:libipopt.so\n"
         "leak:libcoinmumps.so\n"
         "leak:libyaml-cpp.so\n";
}

#if defined(__SANITIZE_THREAD__)
// GCC 12's TSan intercepts pthread_mutex_timedlock but not pthread_mutex_clocklock, which
// libstdc++'s std::timed_mutex::try_lock_until(steady_clock) calls inside Fast DDS 2.9: TSan
// then sees the unlock of a lock it never saw taken ("unlock of an unlocked mutex" in
// StatelessWriter::send_nts) and misses every ordering that lock gives. Defined here, in the
// executable, this one takes precedence over glibc's for the libraries too and reaches the
// intercepted pthread_mutex_timedlock with the same deadline on CLOCK_REALTIME.
int pthread_mutex_clocklock(pthread_mutex_t* m, clockid_t clock,
                            const struct timespec* abstime) noexcept {
  if (clock == CLOCK_REALTIME) return pthread_mutex_timedlock(m, abstime);
  timespec now_clock{}, now_real{};
  clock_gettime(clock, &now_clock);
  clock_gettime(CLOCK_REALTIME, &now_real);
  constexpr long long kNs = 1000000000LL;
  long long left =
      (abstime->tv_sec - now_clock.tv_sec) * kNs + (abstime->tv_nsec - now_clock.tv_nsec);
  if (left < 0) left = 0;
  const long long t = now_real.tv_sec * kNs + now_real.tv_nsec + left;
  const timespec real{static_cast<time_t>(t / kNs), static_cast<long>(t % kNs)};
  return pthread_mutex_timedlock(m, &real);
}
#endif
}
