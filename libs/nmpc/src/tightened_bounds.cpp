#include "gustguard/nmpc/tightened_bounds.hpp"

#include <algorithm>
#include <cmath>

#include "gustguard/bound/identification.hpp"

namespace gustguard::nmpc {

TightenedBounds::TightenedBounds(const TighteningParams& p, int horizon, double step_s)
    : p_(p), horizon_(std::clamp(horizon, 1, kMaxHorizon)), step_s_(step_s) {
  update(0.0);
}

// Eq. 21 lives in one place, libs/bound (the offline identification inverts it).
double TightenedBounds::deviation(double wbar, double l, double tau) {
  if (!(wbar > 0.0)) return 0.0;
  return bound::deviation_bound(wbar, l, tau);
}

void TightenedBounds::update(double wbar) {
  wbar_ = wbar;
  for (int i = 1; i <= horizon_; ++i) {
    dev_[i - 1] = deviation(wbar, p_.lipschitz, i * step_s_);
    half_[i - 1] = std::max(p_.margin_rad, p_.limit_rad - dev_[i - 1]);
  }
}

}  // namespace gustguard::nmpc
