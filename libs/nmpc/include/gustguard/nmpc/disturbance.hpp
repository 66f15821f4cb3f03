#pragma once
// The disturbance a prediction carries (docs/nmpc.md, "Disturbance-aware prediction"): an
// acceleration on the h'' and alpha'' rows, the estimate w that INDI makes at the solve (eq. 11),
// extrapolated over the horizon by a law. The shooting map then integrates
//   [h'', alpha''] = f(x) + g beta + w(tau),   tau = time since the solve,
// and its derivatives in the states and inputs are unchanged in form: w does not depend on them.
#include <Eigen/Dense>
#include <vector>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/nmpc/gust_preview.hpp"

namespace gustguard::nmpc {

enum class DisturbanceLaw {
  kNone,   // the nominal model: the paper's NMPC
  kHold,   // w(tau) = w0: the estimate held over the horizon
  kDecay,  // w(tau) = w0 exp(-tau / decay_s)
  // The prediction sees the true gust velocity over the horizon (and no estimate): the preview a
  // controller with perfect knowledge of the gust's next horizon would have. For studies only; no
  // scenario selects it.
  kGustPreview,
  // A gust sensor's preview (GustPreview) where its reports cover the horizon, the gust there
  // instead of the estimate; kDecay beyond it, and over the whole horizon without a fresh
  // preview (DisturbanceInput::preview null): the realisable form of kGustPreview.
  kPreview
};
const char* to_string(DisturbanceLaw law);

struct DisturbanceConfig {
  DisturbanceLaw law = DisturbanceLaw::kNone;
  double decay_s = 0.05;  // [s] time constant of kDecay
  model::Gust gust;       // kGustPreview: the gust the prediction sees
};

// What a solve is told besides the state.
struct DisturbanceInput {
  Eigen::Vector2d w = Eigen::Vector2d::Zero();  // [m/s^2, rad/s^2] the estimate at the solve
  double t_s = 0.0;  // [s] the solve's time on the gust's clock (kGustPreview, kPreview)
  // kPreview: the sensor's reports (null: none fresh, the decay law over the whole horizon).
  const GustPreview* preview = nullptr;
};

// The law's acceleration [m/s^2, rad/s^2] tau [s] after the solve (zero for kNone and
// kGustPreview, which carries the gust instead; kPreview's decay, for where the preview ends).
Eigen::Vector2d extrapolate(const DisturbanceConfig& c, const DisturbanceInput& d, double tau_s);

// The forcing of every RK4 step of a horizon of `horizon` intervals of step_s [s], each in
// `substeps` steps: out[i * substeps + s] acts over step s of interval i. False (out cleared)
// for kNone: the nominal model needs no forcing.
bool horizon_forcing(const DisturbanceConfig& c, const DisturbanceInput& d, int horizon,
                     double step_s, int substeps, std::vector<model::StepForcing>* out);

}  // namespace gustguard::nmpc
