#pragma once
// Eq. 21 and the offline identification of wbar (docs/indi.md, "The bound", paper
// 5.1-5.2, 5.4).
//
// Eq. 21 bounds the pitch deviation between the nominal prediction and the real wing tau after
// the solve, for a residue bounded by wbar and a Lipschitz constant l:
//   B_a(tau; wbar) = wbar / l^2 (exp(l tau) - 1) - wbar / l tau = wbar * shape(l, tau)   [rad].
// B_a is linear in wbar, so the smallest wbar that bounds every observed deviation is the largest
// ratio |deviation| / shape(l, tau) over them. The NMPC's tightening (TightenedBounds) calls
// deviation_bound() so that the formula lives in one place.
#include <vector>

namespace gustguard::bound {

// shape(l, tau) = (exp(l tau) - 1 - l tau) / l^2 [s^2], computed without cancellation; the limit
// l -> 0 is tau^2 / 2. l [1/s] >= 0, tau [s] >= 0.
double deviation_shape(double l, double tau);
// B_a(tau; wbar) [rad] for wbar [rad/s^2].
inline double deviation_bound(double wbar, double l, double tau) {
  return wbar * deviation_shape(l, tau);
}

// One observation: the pitch the plan predicted `step` steps (tau_s) after its solve, against the
// real pitch at that time.
struct PitchDeviation {
  long tick = -1;          // tick the plan was solved at
  int step = 0;            // i >= 1
  double tau_s = 0.0;      // [s] i T / N
  double deviation = 0.0;  // [rad] real - predicted
};

struct Identification {
  double wbar = 0.0;     // [rad/s^2] the smallest bound for every deviation (0 if none)
  long used = 0;         // deviations that entered (finite, tau > 0)
  PitchDeviation worst;  // the deviation that sets wbar
};

// The smallest wbar with |deviation| <= B_a(tau; wbar) for every deviation given.
Identification identify_wbar(const std::vector<PitchDeviation>& deviations, double l);

// Collects the deviations of a run: every plan's predicted pitch at steps 1..applied (the steps
// it is applied over: nmpc_period_ticks of them, one with a plan every tick) against the real
// pitch at those ticks. Works on plain numbers so that it needs no NMPC type.
class DeviationCollector {
 public:
  // step_s [s] = T / N; applied_steps >= 1 is how many ticks each plan is used for.
  DeviationCollector(double step_s, int applied_steps);

  // A plan solved at `tick`: alpha_pred[i - 1] is its predicted pitch x*_i[alpha] [rad] at step
  // i = 1..n (n >= applied_steps for all steps to be compared).
  void add_plan(long tick, const double* alpha_pred, int n);
  // The real pitch [rad] at the start of `tick` (sample 10 tick). Ticks in increasing order.
  void add_measurement(long tick, double alpha);

  const std::vector<PitchDeviation>& deviations() const { return out_; }

 private:
  struct Pending {
    long tick;
    std::vector<double> alpha;  // steps 1..applied
  };
  double step_s_;
  int applied_;
  std::vector<Pending> pending_;
  std::vector<PitchDeviation> out_;
};

}  // namespace gustguard::bound
