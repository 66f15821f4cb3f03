#pragma once
// The offset of this host's clock to another's, NTP-style, from the round trips of ticks
// (docs/architecture.md, "Several hosts"): a state leaves the plant's host at t1 (its clock), the
// worker takes it at t2 and publishes the plan at t3 (the worker's clock), indi takes that plan at
// t4 (the plant's host's clock). With one-way delays d1, d2 >= 0 and offset theta (ours minus
// theirs): t2 - t1 = d1 + theta, t4 - t3 = d2 - theta, so theta lies within delta / 2 of
// ((t2 - t1) + (t3 - t4)) / 2, where delta = (t4 - t1) - (t3 - t2) is the round trip on the
// wire. Of the last kWindow exchanges the one with the smallest delta gives the estimate (NTP's
// clock filter): its uncertainty is that delta / 2, the least of the window.
#include <array>
#include <cstdint>

namespace gustguard::scheme {

class ClockOffset {
 public:
  static constexpr int kWindow = 64;  // [-] exchanges (0.64 s of plans at 100 Hz)

  // One exchange [ns]; an inconsistent one (negative round trip: a clock stepped) is dropped.
  void exchange(std::uint64_t t1, std::uint64_t t2, std::uint64_t t3, std::uint64_t t4) {
    const double a = static_cast<double>(static_cast<std::int64_t>(t2 - t1));
    const double b = static_cast<double>(static_cast<std::int64_t>(t3 - t4));
    const double delta = static_cast<double>(static_cast<std::int64_t>(t4 - t1)) -
                         static_cast<double>(static_cast<std::int64_t>(t3 - t2));
    if (!(delta >= 0.0)) return;
    ring_[static_cast<size_t>(n_ % kWindow)] = {0.5 * (a + b), delta};
    ++n_;
    best_ = 0;
    const long filled = n_ < kWindow ? n_ : kWindow;
    for (long i = 1; i < filled; ++i)
      if (ring_[static_cast<size_t>(i)].delta_ns < ring_[static_cast<size_t>(best_)].delta_ns)
        best_ = i;
  }
  bool known() const { return n_ > 0; }
  long exchanges() const { return n_; }
  double offset_ns() const { return known() ? ring_[static_cast<size_t>(best_)].theta_ns : 0.0; }
  double uncertainty_ns() const {
    return known() ? 0.5 * ring_[static_cast<size_t>(best_)].delta_ns : 0.0;
  }

 private:
  struct Sample {
    double theta_ns = 0.0;  // [ns]
    double delta_ns = 0.0;  // [ns]
  };
  std::array<Sample, kWindow> ring_{};
  long n_ = 0;
  long best_ = 0;
};

}  // namespace gustguard::scheme
