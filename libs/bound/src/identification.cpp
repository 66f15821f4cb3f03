#include "gustguard/bound/identification.hpp"

#include <cmath>
#include <stdexcept>

namespace gustguard::bound {

double deviation_shape(double l, double tau) {
  if (!(tau > 0.0)) return 0.0;
  if (!(l > 0.0)) return 0.5 * tau * tau;
  const double x = l * tau;
  // exp(x) - 1 - x loses every digit to cancellation as x -> 0; its series does not.
  const double e = x < 1e-3 ? x * x * (0.5 + x * (1.0 / 6.0 + x / 24.0)) : std::expm1(x) - x;
  return e / (l * l);
}

Identification identify_wbar(const std::vector<PitchDeviation>& deviations, double l) {
  Identification id;
  for (const PitchDeviation& d : deviations) {
    const double s = deviation_shape(l, d.tau_s);
    if (!(s > 0.0) || !std::isfinite(d.deviation) || !std::isfinite(s)) continue;
    ++id.used;
    const double ratio = std::fabs(d.deviation) / s;  // [rad/s^2]
    if (ratio > id.wbar || id.used == 1) {
      id.wbar = ratio;
      id.worst = d;
    }
  }
  return id;
}

DeviationCollector::DeviationCollector(double step_s, int applied_steps)
    : step_s_(step_s), applied_(applied_steps) {
  if (!(step_s > 0.0)) throw std::invalid_argument("deviation collector: step must be positive");
  if (applied_steps < 1) throw std::invalid_argument("deviation collector: applied steps >= 1");
}

void DeviationCollector::add_plan(long tick, const double* alpha_pred, int n) {
  Pending p{tick, {}};
  const int m = n < applied_ ? n : applied_;
  p.alpha.assign(alpha_pred, alpha_pred + (m > 0 ? m : 0));
  pending_.push_back(std::move(p));
}

void DeviationCollector::add_measurement(long tick, double alpha) {
  std::size_t keep = 0;
  for (std::size_t j = 0; j < pending_.size(); ++j) {
    Pending& p = pending_[j];
    const long i = tick - p.tick;  // step of the plan this measurement falls on
    if (i >= 1 && i <= static_cast<long>(p.alpha.size())) {
      out_.push_back(PitchDeviation{p.tick, static_cast<int>(i), static_cast<double>(i) * step_s_,
                                    alpha - p.alpha[static_cast<std::size_t>(i - 1)]});
    }
    // A plan is done once its last compared step has passed.
    if (i < static_cast<long>(p.alpha.size())) {
      if (keep != j) pending_[keep] = std::move(p);
      ++keep;
    }
  }
  pending_.resize(keep);
}

}  // namespace gustguard::bound
