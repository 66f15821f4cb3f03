#include "gustguard/nmpc/disturbance.hpp"

#include <cmath>
#include <iterator>

namespace gustguard::nmpc {

const char* to_string(DisturbanceLaw law) {
  // By the enum's value.
  static constexpr const char* kNames[] = {"none", "hold", "decay", "gust_preview", "preview"};
  const auto i = static_cast<size_t>(law);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

Eigen::Vector2d extrapolate(const DisturbanceConfig& c, const DisturbanceInput& d, double tau_s) {
  switch (c.law) {
    case DisturbanceLaw::kHold:
      return d.w;
    case DisturbanceLaw::kDecay:
    case DisturbanceLaw::kPreview:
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
      } else if (c.law == DisturbanceLaw::kPreview) {
        // Each of the step's three times on its own: the previewed gust where the reports
        // reach, the decayed estimate after.
        const double taus[3] = {tau, tau + 0.5 * h, tau + h};
        f = model::StepForcing::none();
        for (int k = 0; k < 3; ++k) {
          double g = 0.0;  // [m/s]
          if (d.preview != nullptr && d.preview->gust_at(d.t_s + taus[k], &g)) {
            f.gust_mps[static_cast<size_t>(k)] = g;
          } else {
            f.accel[static_cast<size_t>(k)] = extrapolate(c, d, taus[k]);
            f.has_accel = true;
          }
        }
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
