#pragma once
// A gust sensor ahead of the wing (a nose-boom vane, a Doppler LIDAR): it sees the vertical gust
// at a distance d upstream, which reaches the wing lead_s = d / U later (docs/nmpc.md, "Preview
// of the gust"). What it reports lags the gust it sees by its own first-order dynamics and
// carries seeded white noise; it reports every 1000 / rate_hz plant samples. No clock of its
// own: it is stepped once per 1 kHz plant sample, so a run in one process and the
// gustguard-gustsensor service report the very same numbers. It was on before the run: the first
// step also gives the reports of the lead_s before time 0 (what reaches the wing from time 0 on).
#include <cmath>
#include <random>

#include "gustguard/model/gust.hpp"

namespace gustguard::model {

struct GustSensorConfig {
  double lead_s = 0.0;         // [s] tau = d / U: how much earlier the sensor sees the gust
  double bandwidth_hz = 0.0;   // [Hz] of the first-order lag; 0: none (the gust as it is)
  double noise_std_mps = 0.0;  // [m/s] white measurement noise, standard deviation
  int period_samples = 1;      // [1 kHz samples] between reports (1000 / rate_hz)
  unsigned long seed = 1;      // of the noise
  // [s] the sensor reports nothing over [outage_start_s, outage_start_s + outage_s): a lost
  // sensor, for the fallback (0: never).
  double outage_start_s = 0.0;
  double outage_s = 0.0;
};

// One report: the gust the sensor measured at sample seq (time t_s; before time 0 for the
// reports of the first step), which reaches the wing at t_s + lead_s.
struct GustMeasurement {
  long seq = 0;
  double t_s = 0.0;       // [s]
  double lead_s = 0.0;    // [s]
  double gust_mps = 0.0;  // [m/s]
};

class GustSensor {
 public:
  GustSensor(const GustSensorConfig& c, const Gust& gust, double dt_s);

  // Plant sample seq (time seq dt): the sensor's dynamics advance to it, and report(m) is called
  // for every report on the way (seq on the sensor's period, outside an outage). The first call
  // starts lead_s before time 0. Call for seq 0, 1, 2, ... in order.
  template <class Report>
  void step(long seq, Report&& report) {
    if (!started_) {
      next_ = first_sample();
      started_ = true;
      y_ = gust_.velocity(static_cast<double>(next_) * dt_ + c_.lead_s);  // settled on its air
    }
    for (; next_ <= seq; ++next_) {
      GustMeasurement m;
      if (sample(next_, &m)) report(m);
    }
  }

  const GustSensorConfig& config() const { return c_; }

  // The sample of the sensor's first report (the first step starts lead_s before time 0).
  long first_sample() const { return -static_cast<long>(std::ceil(c_.lead_s / dt_ - 1e-9)); }
  // The newest sample at or before seq the sensor reports on (its period, outside an outage),
  // or first_sample() - 1 if none: what a reader of its reports waits for before it solves from
  // sample seq (the gustguard-nmpc worker in lockstep). Needs no step().
  long newest_report_through(long seq) const;

 private:
  GustSensorConfig c_;
  Gust gust_;
  double dt_;  // [s]
  double a_;   // [-] lag's update gain per sample, 1 - exp(-dt / T); 1 without a lag
  // Sample i: the lag advances and the noise is drawn; true with a report in *m.
  bool sample(long i, GustMeasurement* m);
  bool reports_at(long i) const;  // on the period, outside an outage

  double y_ = 0.0;  // [m/s] the lagged gust
  bool started_ = false;
  long next_ = 0;  // the next sample to take
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace gustguard::model
