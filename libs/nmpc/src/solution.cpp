// The plan from a solution of either formulation.
#include <algorithm>

#include "nlp_adapter.hpp"

namespace gustguard::nmpc::detail {

void fill_plan(const Ocp& ocp, const std::vector<double>& x, Plan* P) {
  const int N = ocp.horizon();
  for (int i = 1; i <= N; ++i) P->x[i] = ocp.state(x.data(), i);
  for (int i = 0; i < N; ++i) P->u[i] = ocp.input(x.data(), i);
  for (int i = 1; i <= N; ++i) P->slack[i - 1] = x[ocp.is(i)];
}

void fill_plan(CondensedOcp& ocp, const std::vector<double>& x, Plan* P) {
  const int N = ocp.horizon();
  const TightenedBounds& b = ocp.ms().bounds();
  for (int i = 1; i <= N; ++i) {
    P->x[i] = ocp.state(x.data(), i);
    // The pitch rows are nonlinear here, so Ipopt meets them to constr_viol_tol (plus its
    // bound relaxation), about 1e-8 rad, not exactly as the linear rows of multiple shooting:
    // the plan reports the slack its own pitch needs (at most ~2e-8 rad more than Ipopt's).
    const double a = P->x[i][model::kAlpha];
    P->slack[i - 1] = std::max({x[ocp.is(i)], a - b.hi(i), b.lo(i) - a});
  }
  for (int i = 0; i < N; ++i) P->u[i] = ocp.input(x.data(), i);
}

}  // namespace gustguard::nmpc::detail
