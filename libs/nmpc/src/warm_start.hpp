#pragma once
// The warm-start policy (docs/nmpc.md, "Solver and warm start"): which start a solve uses, and
// the previous solution shifted one step as its starting point, per formulation. Internal to
// libs/nmpc.
#include "gustguard/nmpc/condensed_ocp.hpp"
#include "gustguard/nmpc/ocp.hpp"
#include "tnlp_base.hpp"

namespace gustguard::nmpc::detail {

enum class StartMode : int {
  kCold = 0,    // u = 0, states simulated from x0, Ipopt's own multipliers
  kPrimal = 1,  // the shifted point, Ipopt's own multipliers
  kFull = 2     // the shifted point and its shifted multipliers
};

// `warm`: warm starts are on and the previous solve left a point to shift. The multipliers are
// shifted too only after an easy solve (at most `full_warm_iterations`): while the active set
// moves, shifted multipliers cost iterations.
inline StartMode start_mode(bool warm, int last_iterations, int full_warm_iterations) {
  if (!warm) return StartMode::kCold;
  return last_iterations <= full_warm_iterations ? StartMode::kFull : StartMode::kPrimal;
}

// Multiple shooting: stage i takes stage i+1's values, the last stage repeats the last input and
// simulates the terminal state, multipliers shift the same way; with `rollout` the states are
// re-simulated from the new measurement under the shifted inputs and the slacks follow the
// pitch. x~_0 is the measurement.
void shift_solution(const Ocp& ocp, const PrimalDual& sol, PrimalDual* start, bool rollout);

// Single shooting: inputs, slacks and their multipliers one step ahead (last repeated), pitch
// multipliers by one row pair, slacks reset to the violation of the pitch simulated from the new
// measurement.
void shift_solution(CondensedOcp& ocp, const PrimalDual& sol, PrimalDual* start);

}  // namespace gustguard::nmpc::detail
