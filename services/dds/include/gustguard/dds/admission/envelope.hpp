#pragma once
// What a sample of one run may say and still be one the wing could be in: the physical envelope
// dds::check holds every sample to, derived from the run's scenario (model, parameters, gust,
// sensors, controller) by simulating the wing's worst cases (docs/architecture.md, "Validation",
// has the method and the headline scenario's numbers). No DDS here.
#include <array>
#include <string>

#include "gustguard/model/types.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::dds {

struct Envelope {
  // [m, rad, m/s, rad/s, rad] |x_i| of the true state (Truth) and of the measured one (State:
  // sensor noise included); a plan's predicted states x* within `prediction`.
  std::array<double, model::kNx> truth{};
  std::array<double, model::kNx> measured{};
  std::array<double, model::kNx> prediction{};
  double beta_max = 0.0;                // [rad] |beta_c|, |u*|: the actuator limit (plus rounding)
  double gust_max = 0.0;                // [m/s] 0 <= gust <= gust_max
  double beta_d_max = 0.0;              // [rad] |beta_d|: INDI's desired deflection is not limited
  std::array<double, 2> disturbance{};  // [m/s^2, rad/s^2] |w_h|, |w_alpha|
  std::array<double, 2> residue{};      // [m/s^2, rad/s^2] |w_res_h|, |w_res_alpha|
  double wbar_max = 0.0;                // [rad/s^2] a bound, a plan's wbar
  double pitch_limit = 0.0;             // [rad] |alpha_lo|, |alpha_hi| of a plan
  double dt_s = 0.001;                  // [s] sim_time_s = seq dt_s
  int horizon = 0;                      // a plan's N
  double step_s = 0.0;                  // [s] a plan's T / N
  int max_iterations = 0;               // Ipopt's limit
  long window_fill_max = 0;             // residues a bound's window can hold
  // sensors.gust_preview (a GustReport): the sensor's lead, its first report's sample (the
  // first step reports the lead before time 0) and |gust_mps| (the gust plus its noise).
  bool preview = false;
  double preview_lead_s = 0.0;    // [s]
  long preview_first_sample = 0;  // [-]
  double preview_gust_max = 0.0;  // [m/s]
  // The worst case did not stay finite (a scenario far outside the model's range): the envelope
  // is then the loose one below, and `why` says so.
  bool diverged = false;
  std::string why;

  // Loose limits, far outside anything this wing does, for a run whose worst case diverges.
  static Envelope loose(const scenario::Scenario& s);
};

// The envelope of scenario s: the peaks over the worst cases, times kMargin, plus noise.
Envelope envelope_of(const scenario::Scenario& s);

// The factor on every simulated peak: the worst-case flap histories below are a handful, not a
// proof, and a controller's history or the sensor delay may reach a little further.
inline constexpr double kEnvelopeMargin = 1.5;
// Gaussian sensor noise: a measured value may lie this many standard deviations off (a false
// rejection then has a probability of about 1e-15 per value).
inline constexpr double kNoiseSigmas = 8.0;

}  // namespace gustguard::dds
