#pragma once
// The smallest real control scheme, and the example of docs/extending.md: a proportional-
// derivative pitch damper on the measured state, beta_c = -(k_alpha alpha + k_alphadot alphadot),
// clamped to the flap's limits. No model, no solver: a baseline to compare the NMPC schemes with.
#include <algorithm>
#include <cmath>

#include "gustguard/scheme/control_scheme.hpp"

namespace gustguard::scheme {

class PitchDamper final : public ControlScheme {
 public:
  explicit PitchDamper(const scenario::Scenario& s)
      : k_alpha_(s.scheme_params.at("k_alpha")),        // [rad/rad]
        k_alphadot_(s.scheme_params.at("k_alphadot")),  // [rad/(rad/s)]
        beta_max_(s.params.beta_max) {}

  std::string name() const override { return "pitch_damper"; }
  void on_sample(long, double, const model::State& x) override { x_ = x; }
  TickOutput on_tick(const TickTime&) override {
    const double u = -(k_alpha_ * x_[model::kAlpha] + k_alphadot_ * x_[model::kAlphadot]);
    return {std::clamp(std::isfinite(u) ? u : 0.0, -beta_max_, beta_max_)};
  }

 private:
  double k_alpha_, k_alphadot_, beta_max_;
  model::State x_ = model::State::Zero();
};

}  // namespace gustguard::scheme
