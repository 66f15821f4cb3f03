#pragma once
// The simulated wing: the true state integrated with the gust at 1 kHz, and what the sensors
// report of it (noise and delay from the scenario). Controllers only ever see measured().
#include <deque>
#include <random>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/wing_model.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::sim {

class Plant {
 public:
  explicit Plant(const scenario::Scenario& s);

  // The flap command [rad] the actuator holds from now on, clamped to its limits (the hard bound
  // |beta_c| <= beta_max; not finite: 0).
  void hold(double beta_c);
  double command() const { return beta_c_; }  // [rad] the command held, as clamped
  // Advances one step dt with the command held.
  void step();
  void step(double beta_c) {
    hold(beta_c);
    step();
  }

  long seq() const { return seq_; }  // sample index: 0 is the initial state
  double time() const { return seq_ * dt_; }
  const model::State& truth() const { return x_; }
  double gust_velocity() const { return gust_.velocity(time()); }
  // The sensor reading of sample seq(): the state delay_ms ago, plus noise.
  const model::State& measured() const { return measured_; }
  const model::WingModel& model() const { return model_; }

 private:
  void sense();

  model::WingModel model_;
  model::Gust gust_;
  double dt_;
  double beta_max_;
  double beta_c_ = 0.0;  // [rad]
  long seq_ = 0;
  model::State x_;
  model::State measured_;
  scenario::SensorConfig sensors_;
  std::deque<model::State> history_;  // for the sensor delay
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace gustguard::sim
