#pragma once
// The tightened pitch constraint of the robust NMPC (paper eq. 19-21, docs/nmpc.md, "Tightened
// constraints"): the nominal +/-limit shrunk by the worst pitch deviation a residue bounded by
// wbar can cause i steps ahead, never tighter than the +/-margin that keeps the set non-empty.
#include <array>

#include "gustguard/nmpc/plan.hpp"

namespace gustguard::nmpc {

struct TighteningParams {
  double lipschitz = 15.0;                 // l [1/s]
  double limit_rad = 0.3490658503988659;   // [rad] nominal |alpha| limit (20 deg)
  double margin_rad = 0.0872664625997165;  // [rad] tightest allowed half-width (5 deg)
};

class TightenedBounds {
 public:
  TightenedBounds(const TighteningParams& p, int horizon, double step_s);

  // B_a at time tau [s] after the measurement for residue bound wbar [rad/s^2] (eq. 21) [rad]:
  // wbar/l^2 (exp(l tau) - 1) - wbar/l tau. Zero for wbar <= 0.
  static double deviation(double wbar, double lipschitz, double tau_s);

  // Recomputes the bounds of steps 1..N for wbar [rad/s^2].
  void update(double wbar);

  int horizon() const { return horizon_; }
  double wbar() const { return wbar_; }
  // Step i = 1..N: B_a(i) and the pitch interval [lo, hi] [rad].
  double deviation(int i) const { return dev_[i - 1]; }
  double lo(int i) const { return -half_[i - 1]; }
  double hi(int i) const { return half_[i - 1]; }

 private:
  TighteningParams p_;
  int horizon_;
  double step_s_;
  double wbar_ = 0.0;
  std::array<double, kMaxHorizon> dev_{};
  std::array<double, kMaxHorizon> half_{};
};

}  // namespace gustguard::nmpc
