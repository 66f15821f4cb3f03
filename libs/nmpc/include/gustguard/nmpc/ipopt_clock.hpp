#pragma once
// Ipopt 3.11 times each of its internal tasks with getrusage(RUSAGE_SELF), about a hundred
// system calls per iteration (about 1.2 us each in this VM, some 17 % of a solve), and has no
// option to stop (timing_statistics arrived in 3.14). ipopt_clock.cpp defines getrusage for the
// process; while a QuietIpoptClock lives on a thread, that thread's getrusage(RUSAGE_SELF)
// answers from the vDSO monotonic clock instead of the kernel (docs/nmpc.md, "Ipopt's clock").
// Every other call, and every other thread, gets the kernel's answer.
namespace gustguard::nmpc::detail {

class QuietIpoptClock {
 public:
  explicit QuietIpoptClock(bool on);
  ~QuietIpoptClock();
  QuietIpoptClock(const QuietIpoptClock&) = delete;
  QuietIpoptClock& operator=(const QuietIpoptClock&) = delete;

 private:
  bool on_;
};

// Calls answered from the monotonic clock on this thread so far (tests).
long quiet_rusage_calls();

}  // namespace gustguard::nmpc::detail
