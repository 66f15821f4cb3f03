#include "gustguard/indi/command_law.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::indi {
namespace {

constexpr double kSaturatedShare = 0.99;  // "saturated": within 1 % of the limit

Command finish(double u, double limit, bool nonfinite) {
  Command c;
  // The last clamp only removes rounding (u0 + (L - u0) can land one ulp beyond L).
  c.u_c = std::clamp(u, -limit, limit);
  c.saturated = std::fabs(c.u_c) >= kSaturatedShare * limit;
  c.nonfinite = nonfinite;
  return c;
}

}  // namespace

double desired_deflection(const Eigen::Vector2d& g, double beta_ref, const Eigen::Vector2d& w,
                          const Eigen::Vector2d& row_weight) {
  const double ggw = g.dot(row_weight.cwiseProduct(g));
  // g = 0 (no flap authority) has the pseudo-inverse 0: the flap then stays on the plan.
  if (!(ggw > 0.0)) return beta_ref;
  return beta_ref - g.dot(row_weight.cwiseProduct(w)) / ggw;
}

Command clamped_command(double u, double limit) {
  if (!std::isfinite(u)) return finish(0.0, limit, true);
  return finish(u, limit, false);
}

Command bounded_command(double u0, double beta_d, double beta_f, double k_u, double limit) {
  if (!std::isfinite(u0)) return finish(0.0, limit, true);
  u0 = std::clamp(u0, -limit, limit);
  if (!std::isfinite(beta_d) || !std::isfinite(beta_f) || !std::isfinite(k_u)) {
    return finish(u0, limit, true);
  }
  const double X = -k_u * (beta_f - beta_d) + beta_d - u0;  // [rad]
  // Finite inputs can overflow X to +-inf, which tanh takes in its stride; only NaN (inf - inf)
  // is left, and it means no direction is known: hold u0.
  if (std::isnan(X)) return finish(u0, limit, true);
  const double du = X >= 0.0 ? limit - u0 : u0 + limit;  // [rad], in [0, 2 limit]
  if (du <= 0.0) return finish(u0, limit, false);
  return finish(u0 + du * std::tanh(X / du), limit, false);
}

}  // namespace gustguard::indi
