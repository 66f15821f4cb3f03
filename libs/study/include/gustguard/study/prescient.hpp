#pragma once
// The prescient bound: the lowest peak |pitch| (or |plunge|) that any flap history with
// |beta_c| <= beta_max can reach when the gust is known in advance. A min-max optimal control
// problem on the true, gust-aware model, solved with Ipopt from several starts. It is
// non-convex: the best local optimum found is an upper bound of the true limit.
#include <string>
#include <vector>

#include "gustguard/model/gust.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/types.hpp"

namespace gustguard::study {

struct PrescientOptions {
  int state_index = model::kAlpha;  // kAlpha (pitch) or kH (plunge)
  double control_step_s = 0.01;     // flap command held over 10 ms, as the controllers do
  double constraint_step_s = 0.01;  // peak constraints every 10 ms (the peak is checked at 1 ms)
  double tail_s = 0.5;              // horizon = gust end + tail
  int max_iterations = 200;
  // Starting flap histories (names as in prescient.cpp): "zero", "sine" and the bang-bang
  // histories "bang_pos_switch_<ms>ms" / "bang_neg_switch_<ms>ms" (full flap one way, then the
  // other from <ms> after the gust starts). Empty: all of them.
  std::vector<std::string> starts = {"zero", "sine", "bang_neg_switch_200ms",
                                     "bang_pos_switch_100ms"};
  double tolerance = 1e-6;
};

struct PrescientResult {
  double peak = 0.0;            // [rad] or [m]: simulated at 1 ms with the best history
  double peak_deg_or_mm = 0.0;  // the same in deg (pitch) or mm (plunge)
  std::vector<double> beta_c;   // [rad] the best flap history, one value per control step
  double control_step_s = 0.01;
  std::string best_start;  // which start gave it
  int starts = 0;
  int converged_starts = 0;
  std::vector<double> start_peaks;  // simulated peak from every start, same unit as `peak`
  double wall_s = 0.0;
};

// Peak |x[state_index]| of a 1 ms RK4 simulation from x0 (t = 0) over [0, horizon_s], each
// command held over its control step; after the history ends the flap is commanded to zero.
double simulate_peak(const model::Params& p, const model::Gust& g, const model::State& x0,
                     const std::vector<double>& beta_c, double control_step_s, double horizon_s,
                     int state_index);

PrescientResult prescient_bound(const model::Params& p, const model::Gust& g,
                                const model::State& x0, const PrescientOptions& o = {});

}  // namespace gustguard::study
