#include "gustguard/scheme/command_hold.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::scheme {

CommandHold::CommandHold(const scenario::Scenario& s)
    : closed_loop_(s.closed_loop()),
      beta_max_(s.plant_params().beta_max),  // the plant's actuator
      fresh_ns_(1.5 * s.controller.control_period_s * 1e9),
      hold_ns_(s.realtime.command_hold_ms * 1e6) {}

double CommandHold::limited(double beta_c, double beta_max) {
  return std::isfinite(beta_c) ? std::clamp(beta_c, -beta_max, beta_max) : 0.0;
}

bool CommandHold::offer(long tick, double beta_c, std::uint64_t rx_ns) {
  if (tick <= tick_) return false;
  tick_ = tick;
  beta_ = limited(beta_c, beta_max_);
  rx_ns_ = rx_ns;
  return true;
}

CommandHold::Applied CommandHold::lockstep() const {
  if (!closed_loop_) return {};
  return {beta_, 0.0, Source::kFresh};
}

CommandHold::Applied CommandHold::realtime(std::uint64_t now_ns, std::uint64_t start_ns) {
  if (!closed_loop_) return {};
  const std::uint64_t since = tick_ >= 0 ? rx_ns_ : start_ns;
  const double age_ns = static_cast<double>(now_ns - std::min(now_ns, since));
  Applied a;
  a.age_ms = age_ns * 1e-6;
  if (age_ns <= fresh_ns_) {
    a.beta_c = beta_;
    a.source = tick_ >= 0 ? Source::kFresh : Source::kNone;
  } else if (age_ns <= hold_ns_) {
    a.beta_c = beta_;
    a.source = Source::kHeld;
    ++held_;
  } else {
    a.source = Source::kZeroed;
    ++zeroed_;
  }
  return a;
}

}  // namespace gustguard::scheme
