#pragma once
// INDI's command (paper eq. 22-24 and eq. 14, as docs/indi.md, "Filter, estimate, command", states
// them).
//
// Desired deflection (eq. 22): the deflection whose modelled effect g beta_d equals the plan's,
// g beta_ref, minus the estimated disturbance w, in the least-squares sense over the two rows:
//   beta_d = pinv(g) (g beta_ref - w) = beta_ref - (g' W w) / (g' W g),   W = diag(row_weight).
// W = I is the plain Moore-Penrose pseudo-inverse. The rows carry different units (m/s^2, rad/s^2),
// so W is the place to say how much a plunge acceleration is worth against a pitch one.
//
// Command (eq. 23-24 with the du factor the printed eq. 23 lacks):
//   X = -k_u (beta_f - beta_d) + beta_d - u0,  du = L - u0 if X >= 0 else u0 + L,
//   u_c = u0 + du tanh(X / du)  (u_c = u0 where du = 0),    L = 10 deg.
// For |u0| <= L this lies in [-L, L] whatever X is, and is u0 + X for small X.
//
// Residue (eq. 14, with the flap deflection as the model's input): what the nominal prediction
// still meets once the flap is where it is rather than where the plan put it,
//   w_res = w + g (beta_f - beta_ref).
#include <Eigen/Dense>

namespace gustguard::indi {

double desired_deflection(const Eigen::Vector2d& g, double beta_ref, const Eigen::Vector2d& w,
                          const Eigen::Vector2d& row_weight = Eigen::Vector2d::Ones());  // [rad]

struct Command {
  double u_c = 0.0;        // [rad] inside [-limit, limit] for every input
  bool saturated = false;  // |u_c| >= 99 % of the limit
  bool nonfinite = false;  // an input was not finite: u_c is u0 clamped (0 if u0 is not finite)
};

// The bounded law. u0 [rad] is the plan's input, beta_d [rad] the desired deflection, beta_f
// [rad] the filtered deflection, k_u [-] the tracking gain, limit [rad] the deflection limit
// (positive). u0 outside the limits is clamped first (the law needs |u0| <= limit).
Command bounded_command(double u0, double beta_d, double beta_f, double k_u, double limit);

// Clamps a command into the limits without the INDI law (compensation off, fallback); a
// non-finite value gives 0 and the flag.
Command clamped_command(double u, double limit);

inline Eigen::Vector2d residue(const Eigen::Vector2d& w, const Eigen::Vector2d& g, double beta_f,
                               double beta_ref) {
  return w + g * (beta_f - beta_ref);  // [m/s^2, rad/s^2]
}

}  // namespace gustguard::indi
