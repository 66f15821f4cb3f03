#pragma once
// The 1-cos vertical gust (paper eq. 5, docs/model.md, "Gust"), once or repeated on a schedule
// (a long run has something to reject: docs/architecture.md, "Logger and launch.sh").
#include <cmath>
#include <limits>

#include "gustguard/model/types.hpp"

namespace gustguard::model {

struct Gust {
  double amplitude_mps = 0.0;  // [m/s] G, peak of the gust
  double frequency_hz = 2.0;   // [Hz] f; the gust lasts 1/f
  double start_s = 0.0;        // [s] t0
  // [s] a new gust every repeat_s from t0 (at least 1/f: gusts never overlap); 0: one gust.
  double repeat_s = 0.0;
  long repeat_count = 0;  // gusts in all when repeating; 0: no end

  // Vertical gust velocity g_w(t) [m/s]; zero outside [t0 + k T, t0 + k T + 1/f].
  double velocity(double t) const {
    double tau = t - start_s;
    if (tau < 0.0) return 0.0;
    if (repeat_s > 0.0) {
      const double k = std::floor(tau / repeat_s);
      if (repeat_count > 0 && k >= static_cast<double>(repeat_count)) return 0.0;
      tau -= k * repeat_s;
    }
    if (tau > 1.0 / frequency_hz) return 0.0;
    return 0.5 * amplitude_mps * (1.0 - std::cos(2.0 * kPi * frequency_hz * tau));
  }
  bool repeats() const { return repeat_s > 0.0; }
  // [s] the end of the last gust (infinity for a gust repeated without end).
  double end_s() const {
    if (!repeats()) return start_s + 1.0 / frequency_hz;
    if (repeat_count == 0) return std::numeric_limits<double>::infinity();
    return start_s + static_cast<double>(repeat_count - 1) * repeat_s + 1.0 / frequency_hz;
  }
};

}  // namespace gustguard::model
