#pragma once
// The plan the stage and rule tests start from before writing the steps they check.
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::test {

// A usable plan of `horizon` steps that asks and predicts nothing (u* = 0, x* = 0).
inline nmpc::Plan zero_plan(int horizon = 15) {
  nmpc::Plan p;
  p.status = nmpc::SolveStatus::kSuccess;
  p.horizon = horizon;
  return p;
}

}  // namespace gustguard::test
