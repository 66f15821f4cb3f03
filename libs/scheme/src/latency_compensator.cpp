#include "gustguard/scheme/latency_compensator.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::scheme {

LatencyCompensator::LatencyCompensator(const scenario::Scenario& s, std::size_t window)
    : model_(s.params),
      dt_(s.dt_s),
      steps_per_tick_(std::lround(s.controller.control_period_s / s.dt_s)),
      max_lead_(std::max(
          0L, std::lround(s.realtime.plan_max_age_ms * 1e-3 / s.controller.control_period_s))),
      published_(64),
      window_(std::max<std::size_t>(1, window)) {}

void LatencyCompensator::published(long state_tick, long plan_tick) {
  published_[next_] = {state_tick, plan_tick, false};
  last_plan_tick_ = std::max(last_plan_tick_, plan_tick);
  next_ = (next_ + 1) % published_.size();
}

void LatencyCompensator::used(long plan_tick, long k) {
  for (Published& p : published_) {
    if (p.plan_tick != plan_tick || p.used || p.state_tick < 0) continue;
    p.used = true;
    const long d = k - p.state_tick;
    if (d < 0) return;  // not a delay (a command from before the plan's state): ignore
    if (delays_.size() < window_) {
      delays_.push_back(d);
    } else {
      delays_[next_delay_] = d;
      next_delay_ = (next_delay_ + 1) % window_;
    }
    return;
  }
}

long LatencyCompensator::lead_ticks() const {
  if (delays_.empty()) return 0;
  std::vector<long> v = delays_;
  const std::size_t i =
      static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return std::clamp(v[i], 0L, max_lead_);
}

long LatencyCompensator::lead_for(long k, long last_tick) const {
  const long lo = std::max(0L, last_plan_tick_ + 1 - k), hi = last_tick - k;
  if (lo > hi) return -1;
  return std::clamp(lead_ticks(), lo, hi);
}

model::State LatencyCompensator::predict(const model::State& x, long k, long lead,
                                         const nmpc::Plan* prev) const {
  model::State y = x;
  for (long j = k; j < k + lead; ++j) {
    // What indi applies at tick j: the previous plan at its age then (its first step before it).
    const double u =
        prev != nullptr ? prev->u_at(static_cast<int>(std::max(0L, j - prev->tick))) : 0.0;
    for (long i = 0; i < steps_per_tick_; ++i) {
      y = model::rk4_step(model_, y, u, 0.0, dt_, none_);
    }
  }
  return y;
}

}  // namespace gustguard::scheme
