#include "disturbance_laws.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

namespace bench {

using gustguard::model::State;

void LawRecord::add_sample(const gustguard::model::WingModel& m, const State& x, double gust_mps) {
  d_alpha_.push_back((m.accel(x, gust_mps) - m.accel(x, 0.0))[1]);
}

nlohmann::json LawRecord::errors(int per_tick, int horizon, double until_s) const {
  constexpr double kDt = 1e-3;  // [s] sample period
  const double step_s = per_tick * kDt;
  // A law: the alpha'' disturbance it predicts tau [s] after tick k.
  using Law = std::function<double(size_t k, double tau)>;
  const auto w = [&](size_t k) { return estimates_[k][1]; };
  std::vector<std::pair<std::string, Law>> laws = {
      {"none", [](size_t, double) { return 0.0; }},
      {"hold", [&](size_t k, double) { return w(k); }},
  };
  for (double T : {0.02, 0.05, 0.1, 0.2}) {
    laws.push_back({"decay_" + std::to_string(static_cast<int>(1e3 * T)) + "ms",
                    [&, T](size_t k, double tau) { return w(k) * std::exp(-tau / T); }});
  }
  // The estimate's last change carried on: w_k + (w_k - w_{k-1}) tau / T.
  laws.push_back({"ramp", [&](size_t k, double tau) {
                    const double rate = k == 0 ? 0.0 : (w(k) - w(k - 1)) / step_s;
                    return w(k) + rate * tau;
                  }});
  nlohmann::json out;
  const int look = horizon * per_tick;  // samples ahead
  for (const auto& [name, law] : laws) {
    // Squared errors over the whole horizon and at the look-aheads of 1, 5 and N steps.
    double sq = 0.0, sq1 = 0.0, sq5 = 0.0, sqN = 0.0;
    long n = 0, nk = 0;
    for (size_t k = 0; k < estimates_.size(); ++k) {
      const size_t base = k * static_cast<size_t>(per_tick);
      if (base * kDt > until_s || base + look >= d_alpha_.size()) break;
      for (int m = 0; m < look; ++m) {
        const double e = d_alpha_[base + m] - law(k, m * kDt);
        sq += e * e;
        ++n;
      }
      const auto at = [&](int steps) {
        const int m = std::min(steps, horizon) * per_tick - 1;
        const double e = d_alpha_[base + m] - law(k, m * kDt);
        return e * e;
      };
      sq1 += at(1);
      sq5 += at(5);
      sqN += at(horizon);
      ++nk;
    }
    const auto rms = [](double s, long c) { return c > 0 ? std::sqrt(s / c) : 0.0; };
    out[name] = {{"rms_rad_s2", rms(sq, n)},
                 {"rms_step1_rad_s2", rms(sq1, nk)},
                 {"rms_step5_rad_s2", rms(sq5, nk)},
                 {"rms_horizon_rad_s2", rms(sqN, nk)}};
  }
  return out;
}

}  // namespace bench
