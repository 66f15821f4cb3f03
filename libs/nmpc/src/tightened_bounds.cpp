#include "gustguard/nmpc/tightened_bounds.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::nmpc {

TightenedBounds::TightenedBounds(const TighteningParams& p, int horizon, double step_s)
    : p_(p), horizon_(std::clamp(horizon, 1, kMaxHorizon)), step_s_(step_s) {
  update(0.0);
}

double TightenedBounds::deviation(double wbar, double l, double tau) {
  if (!(wbar > 0.0)) return 0.0;
  // expm1 keeps the small-tau difference accurate (l tau = 0.15 at one 10 ms step).
  return wbar / (l * l) * std::expm1(l * tau) - wbar / l * tau;
}

void TightenedBounds::update(double wbar) {
  wbar_ = wbar;
  for (int i = 1; i <= horizon_; ++i) {
    dev_[i - 1] = deviation(wbar, p_.lipschitz, i * step_s_);
    half_[i - 1] = std::max(p_.margin_rad, p_.limit_rad - dev_[i - 1]);
  }
}

}  // namespace gustguard::nmpc
