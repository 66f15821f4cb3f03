#pragma once
// The wing integrated as the plant does (classic RK4 at 1 ms, flap command held over the step),
// with an extra, known term added to the accelerations: the disturbance the tests inject and INDI
// must find. Written here rather than taken from libs/sim so that the injected term is exact.
#include <Eigen/Dense>
#include <functional>

#include "gustguard/model/params.hpp"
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
    const auto f = [&](const model::State& x, double t) {
      model::State dx = model_.derivative(x, beta_c, 0.0);
      const Eigen::Vector2d d = d_(t);
      dx[model::kHdot] += d[0];
      dx[model::kAlphadot] += d[1];
      return dx;
    };
    const model::State k1 = f(x_, t_);
    const model::State k2 = f(x_ + 0.5 * dt * k1, t_ + 0.5 * dt);
    const model::State k3 = f(x_ + 0.5 * dt * k2, t_ + 0.5 * dt);
    const model::State k4 = f(x_ + dt * k3, t_ + dt);
    x_ += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t_ += dt;
  }

 private:
  model::WingModel model_;
  Disturbance d_;
  model::State x_ = model::State::Zero();
  double t_ = 0.0;
};

}  // namespace gustguard::test
