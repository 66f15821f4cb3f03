#include "gustguard/sim/plant.hpp"

#include <algorithm>
#include <cmath>

#include "gustguard/model/rk4.hpp"
#include "gustguard/scheme/command_hold.hpp"

namespace gustguard::sim {

Plant::Plant(const scenario::Scenario& s)
    : model_(s.plant_params()),
      gust_(s.gust),
      dt_(s.dt_s),
      beta_max_(s.plant_params().beta_max),
      x_(s.initial_state),
      sensors_(s.sensors),
      rng_(s.sensors.seed) {
  sense();
}

void Plant::hold(double beta_c) { beta_c_ = scheme::CommandHold::limited(beta_c, beta_max_); }

void Plant::step() {
  x_ = model::rk4_step(model_, x_, beta_c_, time(), dt_, gust_);
  // The actuator is rate-limited by its own dynamics; its position limit is hard.
  x_[model::kBeta] = std::clamp(x_[model::kBeta], -beta_max_, beta_max_);
  ++seq_;
  sense();
}

void Plant::sense() {
  const size_t delay = static_cast<size_t>(std::lround(sensors_.delay_ms * 1e-3 / dt_));
  history_.push_back(x_);
  while (history_.size() > delay + 1) history_.pop_front();
  measured_ = history_.front();  // before delay+1 samples exist, the oldest (initial) state
  for (int i = 0; i < model::kNx; ++i) {
    if (sensors_.noise_std[i] > 0.0) measured_[i] += sensors_.noise_std[i] * normal_(rng_);
  }
}

}  // namespace gustguard::sim
