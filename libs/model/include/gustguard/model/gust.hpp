#pragma once
// The 1-cos vertical gust (paper eq. 5, docs/model.md, "Gust").
#include <cmath>

#include "gustguard/model/types.hpp"

namespace gustguard::model {

struct Gust {
  double amplitude_mps = 0.0;  // [m/s] G, peak of the gust
  double frequency_hz = 2.0;   // [Hz] f; the gust lasts 1/f
  double start_s = 0.0;        // [s] t0

  // Vertical gust velocity g_w(t) [m/s]; zero outside [t0, t0 + 1/f].
  double velocity(double t) const {
    const double tau = t - start_s;
    if (tau < 0.0 || tau > 1.0 / frequency_hz) return 0.0;
    return 0.5 * amplitude_mps * (1.0 - std::cos(2.0 * kPi * frequency_hz * tau));
  }
  double end_s() const { return start_s + 1.0 / frequency_hz; }
};

}  // namespace gustguard::model
