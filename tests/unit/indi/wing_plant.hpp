#pragma once
// The wing integrated as the plant does (the model's RK4 at 1 ms, flap command held over the
// step), with an extra, known term added to the accelerations: the disturbance the tests inject
// and INDI must find. Not libs/sim's plant, so that the injected term is exact and the only one.
#include <Eigen/Dense>
#include <functional>

#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"

namespace gustguard::test {

// d(t) = [d_h [m/s^2], d_alpha [rad/s^2]], added to [h'', alpha''].
using Disturbance = std::function<Eigen::Vector2d(double t)>;

class WingPlant {
 public:
  WingPlant(const model::Params& p, Disturbance d) : model_(p), d_(std::move(d)) {}

  const model::State& x() const { return x_; }
  double t() const { return t_; }
  const model::WingModel& model() const { return model_; }

  void step(double beta_c, double dt = 1e-3) {
    model::StepForcing f;
    f.accel = {d_(t_), d_(t_ + 0.5 * dt), d_(t_ + dt)};
    f.has_accel = true;
    x_ = model::rk4_step(model_, x_, beta_c, dt, f);
    t_ += dt;
  }

 private:
  model::WingModel model_;
  Disturbance d_;
  model::State x_ = model::State::Zero();
  double t_ = 0.0;
};

}  // namespace gustguard::test
