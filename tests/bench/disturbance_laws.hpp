#pragma once
// How well a disturbance law (nmpc/disturbance.hpp) foresees a run's real disturbance: along a
// closed loop, INDI's estimate w_k at every tick and the true disturbance d(t) at every 1 ms
// sample, the acceleration the gust adds to alpha'' (the plant's model with and without it).
// For each law the error e(tau) = d(t_k + tau) - law(w_k, tau) over the horizon.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <vector>

#include "gustguard/model/types.hpp"
#include "gustguard/model/wing_model.hpp"

namespace bench {

class LawRecord {
 public:
  // One 1 ms sample x of the plant under gust velocity gust_mps [m/s], in order from t = 0.
  void add_sample(const gustguard::model::WingModel& m, const gustguard::model::State& x,
                  double gust_mps);
  // The estimate [m/s^2, rad/s^2] at the next tick (every per_tick samples, from t = 0).
  void add_estimate(const Eigen::Vector2d& w) { estimates_.push_back(w); }

  // Per law, over the ticks up to until_s [s]: the RMS of e over the horizon and at the end of
  // step 1, 5 and `horizon` (steps of per_tick samples) [rad/s^2].
  nlohmann::json errors(int per_tick, int horizon, double until_s) const;

 private:
  std::vector<double> d_alpha_;  // [rad/s^2] true alpha'' disturbance per sample
  std::vector<Eigen::Vector2d> estimates_;
};

}  // namespace bench
