#include "gustguard/nmpc/disturbance.hpp"

#include <cmath>
#include <iterator>

namespace gustguard::nmpc {

const char* to_string(DisturbanceLaw law) {
  // By the enum's value.
  static constexpr const char* kNames[] = {"none", "hold", "decay", "gust_preview"};
  const auto i = static_cast<size_t>(law);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

Eigen::Vector2d extrapolate(const DisturbanceConfig& c, const DisturbanceInput& d, double tau_s) {
  switch (c.law) {
    case DisturbanceLaw::kHold:
      return d.w;
    case DisturbanceLaw::kDecay:
      return d.w * std::exp(-tau_s / c.decay_s);
    case DisturbanceLaw::kNone:
    case DisturbanceLaw::kGustPreview:
      break;
  }
  return Eigen::Vector2d::Zero();
}

bool horizon_forcing(const DisturbanceConfig& c, const DisturbanceInput& d, int horizon,
                     double step_s, int substeps, std::vector<model::StepForcing>* out) {
  out->clear();
  if (c.law == DisturbanceLaw::kNone) return false;
  const double h = step_s / substeps;  // [s] one RK4 step, as the shooting map takes it
  out->resize(static_cast<size_t>(horizon * substeps));
  for (int i = 0; i < horizon; ++i) {
    for (int s = 0; s < substeps; ++s) {
      // The shooting map starts interval i at i step_s and advances h per step.
      const double tau = i * step_s + s * h;
      model::StepForcing& f = (*out)[static_cast<size_t>(i * substeps + s)];
      if (c.law == DisturbanceLaw::kGustPreview) {
        f = model::StepForcing::of(c.gust, d.t_s + tau, h);
      } else {
        f.accel = {extrapolate(c, d, tau), extrapolate(c, d, tau + 0.5 * h),
                   extrapolate(c, d, tau + h)};
        f.has_accel = true;
      }
    }
  }
  return true;
}

}  // namespace gustguard::nmpc
